"""Where the stretch glove's fingertip error comes from (seed 001, issue 25): the square-tracing
task of bench/estimate.py, held-out subjects, with each estimated quantity replaced by its true
value in turn (bones, thumb offsets, DIP ratio, each of the 10 joint angles). The drop in the
mean thumb+index tip error says how much each one costs. Synthetic subjects only.

    .venv/bin/python bench/fingertip_budget.py --seed 1      # the first population
    .venv/bin/python bench/fingertip_budget.py --seed 2      # the second

Prints a table, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from graspsim.estimate.bones import zero_pose_signal
from graspsim.estimate.kalman import KalmanFilter, fit_kalman
from graspsim.estimate.personal import StretchEstimator, rest_signal, synthetic_population
from graspsim.estimate.thumb import identify_offsets
from graspsim.glove import stretch_synthetic as ss
from graspsim.hands.hand10 import DEFAULT_DIP_RATIO, fingertip_positions
from graspsim.types import STRETCH_JOINTS


def _tip_error(bones, alpha, gamma, q, dip, true_tips) -> float:
    tips = fingertip_positions(bones, alpha, gamma, q, dip)
    return float(np.linalg.norm(tips[:, :2] - true_tips[:, :2], axis=-1).mean())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=13)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    warnings.filterwarnings("ignore", module="sklearn")
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    subjects, pop = synthetic_population(args.subjects, rng)
    for s in subjects:  # the same draws as bench/estimate.py before its square-tracing part
        ss.session_with_truth(s, rng, donnings=1, cycles=0)
    for s in subjects:
        ss.mocap_thumb_rotations(s, rng)
    rows: dict[str, dict[str, list[float]]] = {}
    angle_err: dict[str, list[np.ndarray]] = {"small": [], "large": []}
    for i, s in enumerate(subjects):
        q = ss.square_tracing_motion(s, rng, ik_every=8)
        jitter = rng.normal(0.0, ss.ANCHOR_STD, 9)
        still = np.deg2rad(0.4) * rng.standard_normal((120, ss.N_JOINTS))
        zero = ss.sensor_counts(s, still, rng, jitter).mean(axis=0)
        rest = ss.sensor_counts(s, still[:60], rng, worn=False).mean(axis=0)
        a, g = identify_offsets(*ss.mocap_thumb_rotations(s, rng))
        counts = ss.sensor_counts(s, q, rng, jitter)
        est = StretchEstimator("counts").fit([p for j, p in enumerate(pop) if j != i])
        r = est.personalise(pop[i].session)
        q_hat = est.joint_filter(r["group"]).run(est.observe(counts, zero, rest,
                                                              r["hand_length_mm"]))
        true_b = s.bones * 1e3
        truth = fingertip_positions(true_b, s.alpha_abd, s.gamma_roll, q, s.dip_ratio)
        case = {"estimated": _tip_error(r["refined_mm"], a, g, q_hat, DEFAULT_DIP_RATIO, truth),
                "true bones": _tip_error(true_b, a, g, q_hat, DEFAULT_DIP_RATIO, truth),
                "true thumb offsets": _tip_error(r["refined_mm"], s.alpha_abd, s.gamma_roll,
                                                 q_hat, DEFAULT_DIP_RATIO, truth),
                "true DIP ratio": _tip_error(r["refined_mm"], a, g, q_hat, s.dip_ratio, truth),
                "true angles": _tip_error(r["refined_mm"], a, g, q, DEFAULT_DIP_RATIO, truth)}
        # the angle estimator's limits: the exact sensor model (linearised observation), and a
        # Kalman model fitted on the wearer's own calibration session (true angles: a bound)
        lin = StretchEstimator("linearised").fit([p for j, p in enumerate(pop) if j != i])
        r_lin = lin.personalise(pop[i].session)
        q_lin = lin.joint_filter(r_lin["group"]).run(lin.observe(counts, zero, rest,
                                                                 r_lin["hand_length_mm"]))
        case["linearised sensor"] = _tip_error(r["refined_mm"], a, g, q_lin,
                                               DEFAULT_DIP_RATIO, truth)
        own = pop[i].session
        free = np.asarray(own.labels) == "free"
        y_own = est.observe(own.values[free], zero_pose_signal(own), rest_signal(own),
                            r["hand_length_mm"])
        own_kf = KalmanFilter(fit_kalman([pop[i].angles[free]], [y_own]))
        q_own = own_kf.run(est.observe(counts, zero, rest, r["hand_length_mm"]))
        case["own-session Kalman"] = _tip_error(r["refined_mm"], a, g, q_own,
                                                DEFAULT_DIP_RATIO, truth)
        for k, name in enumerate(STRETCH_JOINTS):
            qk = q_hat.copy()
            qk[:, k] = q[:, k]
            case[f"true {name}"] = _tip_error(r["refined_mm"], a, g, qk, DEFAULT_DIP_RATIO,
                                              truth)
        for key, v in case.items():
            rows.setdefault(key, {"small": [], "large": []})[s.group].append(v)
        angle_err[s.group].append(np.rad2deg(np.abs(q_hat - q).mean(axis=0)))
    table = {k: {g: round(float(np.mean(v)), 2) for g, v in d.items() if v}
             for k, d in rows.items()}
    print(f"fingertip error (thumb + index, mean mm), seed {args.seed}, "
          f"{args.subjects} held-out subjects")
    print(f"{'with':28} {'small':>7} {'large':>7}")
    for k, d in table.items():
        print(f"{k:28} {d.get('small', float('nan')):7.2f} {d.get('large', float('nan')):7.2f}")
    angles = {g: dict(zip(STRETCH_JOINTS, np.round(np.mean(v, axis=0), 2).tolist(),
                          strict=True)) for g, v in angle_err.items() if v}
    print("mean joint-angle error (deg):", json.dumps(angles))
    print(json.dumps({"seed": args.seed, "tips_mm": table, "angle_err_deg": angles,
                      "seconds": round(time.perf_counter() - t0, 1)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
