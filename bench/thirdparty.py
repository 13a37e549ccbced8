"""Third-party-style glove sets with real-data effects: 5-fold accuracy and an effect ablation.

For each seed, :func:`graspsim.glove.thirdparty.write_thirdparty_set` writes a set the way
another lab ships one (folder per class incl. a still-hand ``rest`` class, 23 sensors 0-1000
at 100 Hz, ``", "`` separators, files that start mid-grasp or end early) shaped like the
real set kept from the team (by default one subject, 28 files per class, 168 files, recorded
in 3 sessions) with every real-data effect on (sensor noise, drift, cross-talk, slow grasps,
partial holds, session variation). Then the one documented command

    graspsim classify eval --model-type gmm|mlp --protocol kfold --folds 5 \\
        --data DATA --column-map columns.yaml --features features.json

runs with only the set's column map and feature spec (``segmentation: peak``, hold minus
rest), for the GMM and the MLP. ``--ablation`` switches each effect off in turn (and all of
them) and scores, in-process on the CLI's folds and models, this spec and the former
absolute one (velocity segmentation, ``--on-unsegmented steady``) with a nearest-class-mean
baseline: which effect moves accuracy, and by how much. Prints tables and a final JSON line.

    .venv/bin/python bench/thirdparty.py [--seeds 100 101 102] [--ablation]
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
from graspsim.glove.thirdparty import (  # noqa: E402
    EFFECT_NAMES,
    Effects,
    absolute_feature_spec,
    write_thirdparty_set,
)


def cli_accuracy(model_type: str, tp, seed: int, features: Path,
                 extra: tuple[str, ...] = ()) -> tuple[float, dict]:
    """5-fold accuracy of ``classify eval`` (JSON output) and its segmentation counts."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        rc = main(["classify", "eval", "--model-type", model_type, "--protocol", "kfold",
                   "--folds", "5", "--seed", str(seed), "--data", str(tp.root), "--column-map",
                   str(tp.column_map), "--features", str(features), *extra, "--json"])
    if rc != 0:
        raise SystemExit(f"classify eval exited {rc}")
    res = json.loads(out.getvalue())
    return res["accuracy"], res["segmentation"]["counts"]


def scored(tp, spec: dict, seed: int, on_unsegmented: str = "error",
           models: tuple[str, ...] = ("gmm", "mlp")) -> dict:
    """GMM, MLP and nearest-mean 5-fold accuracy in-process (the CLI's models and folds)."""
    from graspsim.cli.classify import make_estimator

    data = load_dataset([tp.root], FeatureSpec.from_dict(spec), column_map=tp.column_map,
                        on_unsegmented=on_unsegmented)
    splits = splits_for("kfold", data.y, data.groups, np.random.default_rng(seed), folds=5)
    out = {}
    for name in models:
        # gmm_diag2: the team's plain 2-component diagonal GMM, the real set's reference figure
        params = {"n_components": 2, "covariance_type": "diag"} if name == "gmm_diag2" else {}
        out[name] = evaluate(lambda i, n=name, p=params: make_estimator(n.split("_")[0], seed + i,
                                                                       p),
                             data.X, data.y, splits).accuracy
    out["nearest_mean"] = evaluate(lambda i: nearest_class_mean(seed + i), data.X, data.y,
                                   splits).accuracy
    return out


def write_set(tmp: str, seed: int, args, effects: Effects):
    return write_thirdparty_set(tmp, np.random.default_rng(seed), args.subjects, args.per_class,
                                effects=effects, sessions=args.sessions)


def headline(args) -> list[dict]:
    rows = []
    for seed in args.seeds:
        with tempfile.TemporaryDirectory() as tmp:
            tp = write_set(tmp, seed, args, Effects())
            gmm, counts = cli_accuracy("gmm", tp, seed, tp.feature_spec)
            mlp, _ = cli_accuracy("mlp", tp, seed, tp.feature_spec)
            kinds = {k: sum(v == k for v in tp.kinds.values())
                     for k in ("full", "mid_grasp", "truncated", "still")}
        rows.append({"seed": seed, "files": len(tp.kinds), "kinds": kinds,
                     "segmentation": counts, "gmm": gmm, "mlp": mlp})
        print(f"seed {seed}: {len(tp.kinds)} files {kinds}  peak spec: GMM {100 * gmm:.1f} %  "
              f"MLP {100 * mlp:.1f} %", flush=True)
    return rows


def ablation(args) -> list[dict]:
    configs = [("all", "all effects", Effects()),
               *((n, f"without {n}", Effects().without(n)) for n in EFFECT_NAMES),
               ("none", "no effect", Effects.off())]
    configs = [(name, fx) for key, name, fx in configs
               if not args.configs or key in args.configs]
    rows = []
    for seed in args.seeds:
        for name, fx in configs:
            with tempfile.TemporaryDirectory() as tmp:
                tp = write_set(tmp, seed, args, fx)
                new = scored(tp, json.loads(tp.feature_spec.read_text()), seed,
                             models=tuple(args.models))
                old = scored(tp, absolute_feature_spec(), seed, "steady", tuple(args.models))
            rows.append({"seed": seed, "config": name, "peak": new, "absolute": old})
            cells = " | ".join(f"{spec}: " + "  ".join(
                f"{k} {100 * v:5.1f}" for k, v in res.items())
                for spec, res in (("peak", new), ("absolute", old)))
            print(f"seed {seed} {name:18s} {cells}", flush=True)
    return rows


def main_bench(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[100, 101, 102])
    ap.add_argument("--subjects", type=int, default=1)
    ap.add_argument("--per-class", type=int, default=28)
    ap.add_argument("--sessions", type=int, default=3)
    ap.add_argument("--ablation", action="store_true",
                    help="switch each effect off in turn (in-process, same folds)")
    ap.add_argument("--no-headline", action="store_true", help="skip the CLI runs")
    ap.add_argument("--configs", nargs="+", metavar="NAME",
                    help="ablation: only these rows ('all', an effect's name, 'none')")
    ap.add_argument("--models", nargs="+", choices=("gmm", "mlp", "gmm_diag2"),
                    default=["gmm", "mlp"],
                    help="ablation: classifiers to score (nearest mean always)")
    args = ap.parse_args(argv)
    out: dict = {"bench": "thirdparty", "subjects": args.subjects, "per_class": args.per_class,
                 "sessions": args.sessions}
    ok = True
    if not args.no_headline:
        rows = headline(args)
        worst = {k: min(r[k] for r in rows) for k in ("gmm", "mlp")}
        print(f"worst over seeds: peak spec GMM {100 * worst['gmm']:.1f} %  MLP "
              f"{100 * worst['mlp']:.1f} %  (goal: GMM and MLP >= 95 %)")
        out.update(rows=rows, worst=worst)
        ok = min(worst["gmm"], worst["mlp"]) >= 0.95
    if args.ablation:
        out["ablation"] = ablation(args)
    print(json.dumps(out))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main_bench())
