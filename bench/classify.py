"""Grasp-type recognition on the shipped recordings: accuracy and streaming latency.

LOSO and seed002 (20 train / 10 test per class, 10 random draws) accuracy of the GMM, the
MLP and a nearest-class-mean baseline on the same splits; per-frame latency p50/p99 of the
online classifier (calibrate + segment + score every frame) and of the bare numpy scoring.
Prints a table, the GMM LOSO confusion matrix, and a final JSON line.
"""

from __future__ import annotations

import json
import os
import sys
import time
import warnings

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from graspsim.assets import data_dir  # noqa: E402
from graspsim.classify.dataset import load_dataset, read_recording  # noqa: E402
from graspsim.classify.evaluate import evaluate, nearest_class_mean, splits_for  # noqa: E402
from graspsim.classify.gmm import GMMGraspClassifier  # noqa: E402
from graspsim.classify.online import OnlineGraspClassifier  # noqa: E402
from graspsim.glove.calibration import Calibration  # noqa: E402
from graspsim.glove.loading import find_calibration  # noqa: E402
from graspsim.glove.rate import sample_rate  # noqa: E402

warnings.filterwarnings("ignore", category=UserWarning)


def percentiles(ns: list[int]) -> tuple[float, float]:
    a = np.array(ns) / 1000.0
    return float(np.percentile(a, 50)), float(np.percentile(a, 99))


def latency(clf, spec, files, every_frame: bool) -> tuple[float, float, int]:
    """Per-frame microseconds of OnlineGraspClassifier.push (+ current() on every frame)."""
    recs = [read_recording(f) for f in files]
    cal = Calibration.load(find_calibration(files[0]))
    online = OnlineGraspClassifier(clf, spec, sample_rate(recs[0]), recs[0].channels, cal)
    frames = np.concatenate([r.values for r in recs])
    times = []
    for _ in range(3):
        online.reset()
        for v in frames:
            t0 = time.perf_counter_ns()
            online.push(v)
            if every_frame:
                online.current()
            times.append(time.perf_counter_ns() - t0)
    return (*percentiles(times[len(frames):]), len(frames))


def score_latency(clf, X) -> tuple[float, float]:
    times = []
    for _ in range(5):
        for x in X:
            t0 = time.perf_counter_ns()
            clf.score_one(x)
            times.append(time.perf_counter_ns() - t0)
    return percentiles(times)


def main() -> int:
    root = data_dir("recordings") / "synthetic"
    t0 = time.time()
    data = load_dataset([root])
    print(f"{len(data.y)} grasps, {len(set(data.groups))} subjects, features "
          f"{data.X.shape[1]}-D ({data.units}), loaded in {time.time() - t0:.1f} s")
    rng = np.random.default_rng(0)
    splits = {"loso": splits_for("loso", data.y, data.groups, rng),
              "seed002": splits_for("seed002", data.y, data.groups, rng, repeats=10)}
    models = {"ncm": lambda i: nearest_class_mean(),
              "gmm": lambda i: GMMGraspClassifier(random_state=i)}
    try:
        from graspsim.classify.mlp import MLPGraspClassifier

        models["mlp"] = lambda i: MLPGraspClassifier(random_state=i)
    except ModuleNotFoundError:
        print("torch missing: MLP skipped")
    acc, results = {}, {}
    for name, make in models.items():
        for proto, sp in splits.items():
            t = time.time()
            res = evaluate(make, data.X, data.y, sp, proto)
            results[(name, proto)] = res
            acc[f"{name}_{proto}"] = round(res.accuracy, 4)
            sa = np.array(res.split_accuracies)
            print(f"{name:4s} {proto:8s} {100 * res.accuracy:5.1f} %  (split mean "
                  f"{100 * sa.mean():.1f} ± {100 * sa.std():.1f}, min {100 * sa.min():.1f})  "
                  f"[{time.time() - t:.1f} s]", flush=True)
    print()
    print("GMM " + results[("gmm", "loso")].table())
    if ("mlp", "loso") in results:
        print()
        print("MLP " + results[("mlp", "loso")].table())
    gmm = GMMGraspClassifier(random_state=0).fit(data.X, data.y)
    files = sorted((root / "s01").glob("*_0[1-4].csv"))
    p50, p99, n = latency(gmm, data.spec, files, every_frame=True)
    e50, e99, _ = latency(gmm, data.spec, files, every_frame=False)
    s50, s99 = score_latency(gmm, data.X)
    print(f"\nstreaming GMM, {n} frames x 3: classify every frame p50 {p50:.1f} µs, p99 "
          f"{p99:.1f} µs; push only (score at key frames) p50 {e50:.1f}, p99 {e99:.1f} µs; "
          f"numpy scoring alone p50 {s50:.1f}, p99 {s99:.1f} µs")
    out = {"accuracy": acc, "gmm_stream_us": {"p50": round(p50, 1), "p99": round(p99, 1)},
           "gmm_push_us": {"p50": round(e50, 1), "p99": round(e99, 1)},
           "gmm_score_us": {"p50": round(s50, 1), "p99": round(s99, 1)},
           "gmm_settings": {k: v for k, v in gmm.get_params().items() if k != "random_state"},
           "gmm_loso_confusion": results[("gmm", "loso")].to_json()["confusion"]}
    if "mlp" in models:
        mlp = models["mlp"](0).fit(data.X, data.y)
        m50, m99 = score_latency(mlp, data.X)
        out["mlp_score_us"] = {"p50": round(m50, 1), "p99": round(m99, 1)}
        print(f"MLP numpy scoring p50 {m50:.1f}, p99 {m99:.1f} µs")
    goals = {"gmm_loso_ge_95": acc["gmm_loso"] >= 0.95,
             "mlp_ge_gmm": acc.get("mlp_loso", 0) >= acc["gmm_loso"],
             "gmm_score_p99_le_50us": s99 <= 50,
             "gmm_every_frame_pipeline_p99_le_50us": p99 <= 50}
    out["goals_met"] = goals
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
