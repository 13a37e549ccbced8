"""CyberGlove streams with and without the Kalman filter (--filter kalman), synthetic subjects.

Joint-angle error against the known truth of the synthetic subjects, recognition accuracy of
the pipeline's online classifier over synthetic sources, and the filter's per-frame cost.
Prints a table and a final JSON line. Run: .venv/bin/python bench/angle_filter.py
"""

from __future__ import annotations

import dataclasses
import json
import time

import numpy as np

from graspsim.estimate.angle_filter import filter_source, filtered, fit_from_calibration
from graspsim.estimate.kalman import KalmanFilter
from graspsim.glove import synthetic as sy
from graspsim.types import GloveFrame


class _TruthSpy:
    """A sensor model that keeps the true angles it is asked to turn into counts."""

    def __init__(self, sensor):
        self.sensor, self.angles = sensor, []

    def to_raw(self, angles_deg, rng):
        self.angles.append(np.array(angles_deg))
        return self.sensor.to_raw(angles_deg, rng)

    def true_calibration(self):
        return self.sensor.true_calibration()


def angle_errors(seeds=range(6), rate_hz: float = 100.0) -> dict:
    """MAE / RMSE (deg) of calibrated angles with and without the filter, and per-frame cost."""
    plain, filt, cost = [], [], []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        subject = sy.make_subject("k", rng)
        cal = subject.sensor.true_calibration()
        model = fit_from_calibration(sy.synthesize_calibration(subject, rng, rate_hz=rate_hz),
                                     cal)
        spy = _TruthSpy(subject.sensor)
        trials = sy.synthesize_subject_set(dataclasses.replace(subject, sensor=spy), 2, rng,
                                           rate_hz=rate_hz)
        raw = np.vstack([t.values for t in trials])
        truth = np.deg2rad(np.vstack(spy.angles))
        channels = trials[0].channels
        a = cal.apply(raw, channels)
        frames = (GloveFrame(i / rate_hz, i, r, channels) for i, r in enumerate(raw))
        b = np.array([f.values for f in filtered(frames, model, cal)])
        plain.append(np.rad2deg(a - truth))
        filt.append(np.rad2deg(b - truth))
        kf = KalmanFilter(model)
        for y in a[:2000]:
            t0 = time.perf_counter_ns()
            kf.step(y)
            cost.append(time.perf_counter_ns() - t0)
    p, f = np.vstack(plain), np.vstack(filt)
    return {"mae_deg": [float(np.abs(p).mean()), float(np.abs(f).mean())],
            "rmse_deg": [float(np.sqrt((p ** 2).mean())), float(np.sqrt((f ** 2).mean()))],
            "p99_us": float(np.percentile(cost, 99) / 1e3)}


def recognition(seeds=range(5)) -> dict:
    """Recognition accuracy and mean recognition latency over synthetic sources."""
    from graspsim.classify.store import load_model
    from graspsim.estimate.angle_filter import synthetic_calibration_filter
    from graspsim.pipeline import Session, SessionConfig
    from graspsim.pipeline.sources import synthetic_source

    model = load_model("default")
    out = {}
    for mode in ("none", "kalman"):
        right = total = 0
        for seed in seeds:
            src = synthetic_source(seed)
            if mode == "kalman":
                src = filter_source(src, synthetic_calibration_filter(100 + seed, src.rate_hz))
            with Session(SessionConfig(hands=("bh3",), seed=seed), model) as session:
                events = session.run_source(src)
            for e in events:
                total += 1
                right += int(e.prediction.label == e.true_label)
        out[mode] = {"accuracy": right / total if total else None, "grasps": total}
    return out


def main() -> int:
    errs = angle_errors()
    rec = recognition()
    print("CyberGlove-22 synthetic subjects, calibrated angles vs truth (synthetic figures)")
    print(f"{'':24}{'no filter':>12}{'kalman':>12}")
    print(f"{'angle MAE (deg)':24}{errs['mae_deg'][0]:12.3f}{errs['mae_deg'][1]:12.3f}")
    print(f"{'angle RMSE (deg)':24}{errs['rmse_deg'][0]:12.3f}{errs['rmse_deg'][1]:12.3f}")
    acc = [rec[m]["accuracy"] for m in ("none", "kalman")]
    print(f"{'recognition accuracy':24}{acc[0]:12.3f}{acc[1]:12.3f}")
    print(f"filter step p99: {errs['p99_us']:.1f} us")
    print(json.dumps({"synthetic": True, **errs, "recognition": rec}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
