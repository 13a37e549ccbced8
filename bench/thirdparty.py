"""Third-party-style glove sets through the public CLI: 5-fold accuracy of GMM and MLP.

For each seed, :func:`graspsim.glove.thirdparty.write_thirdparty_set` writes a set the way
another lab ships one (folder per class incl. a still-hand ``rest`` class, 23 sensors 0-1000
at 100 Hz, ``", "`` separators, files that start mid-grasp or end early). Then
``graspsim classify eval --protocol kfold --folds 5 --on-unsegmented steady`` runs with only
the set's column map and feature spec, for the GMM and the MLP; a nearest-class-mean
baseline is scored on the same features and folds. Prints a table and a final JSON line.

    .venv/bin/python bench/thirdparty.py [--seeds 0 1 2] [--subjects 6] [--per-class 10]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from graspsim.classify.dataset import load_dataset  # noqa: E402
from graspsim.classify.evaluate import evaluate, nearest_class_mean, splits_for  # noqa: E402
from graspsim.classify.features import FeatureSpec  # noqa: E402
from graspsim.cli import main  # noqa: E402
from graspsim.glove.thirdparty import write_thirdparty_set  # noqa: E402


def cli_accuracy(model_type: str, tp, seed: int) -> tuple[float, dict]:
    """5-fold accuracy of ``classify eval`` (JSON output) and its segmentation counts."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(["classify", "eval", "--model-type", model_type, "--protocol", "kfold",
                   "--folds", "5", "--seed", str(seed), "--data", str(tp.root), "--column-map",
                   str(tp.column_map), "--features", str(tp.feature_spec),
                   "--on-unsegmented", "steady", "--json"])
    if rc != 0:
        raise SystemExit(f"classify eval exited {rc}")
    res = json.loads(out.getvalue())
    return res["accuracy"], res["segmentation"]["counts"]


def baseline_accuracy(tp, seed: int) -> float:
    """Nearest class mean on the same features and the same 5 folds as the CLI."""
    spec = FeatureSpec.from_dict(json.loads(Path(tp.feature_spec).read_text()))
    data = load_dataset([tp.root], spec, column_map=tp.column_map, on_unsegmented="steady")
    splits = splits_for("kfold", data.y, data.groups, np.random.default_rng(seed), folds=5)
    return evaluate(lambda i: nearest_class_mean(seed + i), data.X, data.y, splits).accuracy


def main_bench(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--subjects", type=int, default=6)
    ap.add_argument("--per-class", type=int, default=10)
    args = ap.parse_args(argv)
    rows = []
    for seed in args.seeds:
        with tempfile.TemporaryDirectory() as tmp:
            tp = write_thirdparty_set(tmp, np.random.default_rng(seed), args.subjects,
                                      args.per_class)
            n_files = len(tp.kinds)
            unseg = sum(k in ("still", "mid_grasp") for k in tp.kinds.values())
            gmm, counts = cli_accuracy("gmm", tp, seed)
            mlp, _ = cli_accuracy("mlp", tp, seed)
            base = baseline_accuracy(tp, seed)
        rows.append({"seed": seed, "files": n_files, "still_or_mid_grasp": unseg,
                     "segmentation": counts, "gmm": gmm, "mlp": mlp, "nearest_mean": base})
        print(f"seed {seed}: {n_files} files ({unseg} still or mid-grasp; {counts})  "
              f"GMM {100 * gmm:.1f} %  MLP {100 * mlp:.1f} %  nearest mean {100 * base:.1f} %",
              flush=True)
    worst = {k: min(r[k] for r in rows) for k in ("gmm", "mlp", "nearest_mean")}
    print(f"worst over seeds: GMM {100 * worst['gmm']:.1f} %  MLP {100 * worst['mlp']:.1f} %  "
          f"nearest mean {100 * worst['nearest_mean']:.1f} %  (goal: GMM and MLP >= 95 %)")
    print(json.dumps({"bench": "thirdparty", "rows": rows, "worst": worst}))
    return 0 if min(worst["gmm"], worst["mlp"]) >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main_bench())
