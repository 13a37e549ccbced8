"""Seed 001 vs graspsim on synthetic stretch-glove subjects (known truth, held-out subjects).

Prints the seed-vs-ours table and, last, one JSON line. Every "ours" figure is synthetic: the
subjects come from graspsim.glove.stretch_synthetic (assumptions in docs/stretch-glove.md).
Bones and non-calibration joint angles are leave-one-subject-out; self-calibration angles use
a separate free-motion session of calibration subjects. Three Kalman observations: the seed's
counts, the linearised sensor model and ``personal`` (linearised, divided by the wearer's gain
per trace from the refinement poses). Run: .venv/bin/python bench/estimate.py [--seed N]
(``--modes personal --fingertip-subjects 4``: a faster pass for iteration, not for figures).
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from graspsim.estimate.bones import zero_pose_signal
from graspsim.estimate.personal import (
    StretchEstimator,
    refinement_signals,
    rest_signal,
    synthetic_population,
)
from graspsim.estimate.refine import refine
from graspsim.estimate.thumb import identify_offsets
from graspsim.glove import stretch_synthetic as ss
from graspsim.hands.hand10 import FingertipModel, fingertip_positions
from graspsim.types import STRETCH_JOINTS

MODES = ("counts", "linearised", "personal")


def _free(rec, angles):
    mask = np.asarray(rec.labels) == "free"
    return angles[mask], rec.values[mask] - zero_pose_signal(rec)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--subjects", type=int, default=13)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fingertip-subjects", type=int, default=13)
    ap.add_argument("--modes", default=",".join(MODES),
                    help="observations to measure, comma-separated (default all three)")
    args = ap.parse_args()
    modes_run = [m for m in MODES if m in args.modes.split(",")]
    warnings.filterwarnings("ignore", module="sklearn")
    rng = np.random.default_rng(args.seed)
    t_start = time.perf_counter()
    subjects, pop = synthetic_population(args.subjects, rng)
    tests = [ss.session_with_truth(s, rng, donnings=1, cycles=0) for s in subjects]
    n = len(subjects)
    Y = np.array([p.bones_mm for p in pop])

    # -- bones, leave one subject out ---------------------------------------------------------
    init, fin, literal = np.zeros_like(Y), np.zeros_like(Y), np.zeros_like(Y)
    trace_fr = np.linspace(0, 1, 6)
    trace = np.zeros((n, len(trace_fr)))
    held = [StretchEstimator().fit([p for j, p in enumerate(pop) if j != i]) for i in range(n)]
    held_res = []  # bones and group do not depend on the observation: one personalise each
    for i in range(n):
        est = held[i]
        res = est.personalise(pop[i].session)
        held_res.append(res)
        init[i], fin[i] = res["initial_mm"], res["refined_mm"]
        samples = refinement_signals(pop[i].session)
        traj, _ = refine(init[i], np.diag(est.prior_var_), samples, est.likelihood_)
        traj = init[i] + est.refine_weight_ * (traj - init[i])  # the weighted step
        idx = np.minimum((trace_fr * len(traj)).astype(int), len(traj) - 1)
        trace[i] = np.abs(traj[idx] - Y[i]).mean(axis=1)
        trace[i, 0] = np.abs(init[i] - Y[i]).mean()
        lit, _ = refine(init[i], np.diag(est.prior_var_), samples, est.likelihood_,
                        subject_bias=False)
        literal[i] = lit[-1]
    bones_init = float(np.abs(init - Y).mean())
    bones_ref = float(np.abs(fin - Y).mean())
    bones_lit = float(np.abs(literal - Y).mean())
    weights = [e.refine_weight_ for e in held]

    # -- thumb offsets (motion capture of the thumb poses, Eqs. 2-5) --------------------------
    off = []
    for s in subjects:
        rel_meta, rel_prox = ss.mocap_thumb_rotations(s, rng)
        a, g = identify_offsets(rel_meta, rel_prox)
        off.append(np.rad2deg([abs(a - s.alpha_abd), abs(g - s.gamma_roll)]))
    off = np.array(off)

    # -- joint angles and fingertips, for both Kalman observations ----------------------------
    square = []
    for s in subjects[:args.fingertip_subjects]:  # the square-tracing task (Fig. 5), held out
        q = ss.square_tracing_motion(s, rng, ik_every=8)
        jitter = rng.normal(0.0, ss.ANCHOR_STD, 9)
        still = np.deg2rad(0.4) * rng.standard_normal((120, ss.N_JOINTS))
        zero = ss.sensor_counts(s, still, rng, jitter).mean(axis=0)
        rest = ss.sensor_counts(s, still[:60], rng, worn=False).mean(axis=0)
        rel_meta, rel_prox = ss.mocap_thumb_rotations(s, rng)
        square.append((q, ss.sensor_counts(s, q, rng, jitter), zero, rest,
                       identify_offsets(rel_meta, rel_prox)))
    modes = {}
    full_counts = StretchEstimator().fit(pop)
    full_res = [full_counts.personalise(p.session) for p in pop]

    def personalised(est, base, i):
        """``est.personalise(pop[i].session)`` from its bones, with this observation's gain."""
        return {**base[i], "gain": est.wearer_gain(pop[i].session, base[i]["hand_length_mm"])}

    for mode in modes_run:
        full = full_counts.with_observation(mode, pop)
        held_m = [held[i].with_observation(mode, [p for j, p in enumerate(pop) if j != i])
                  for i in range(n)]
        self_err, non_err, tip_err = [], [], {"small": [], "large": []}
        by_group = {"self": {"small": [], "large": []}, "non": {"small": [], "large": []}}
        for i in range(n):
            rec, angles = tests[i]
            mask = np.asarray(rec.labels) == "free"
            q = angles[mask]
            zero, rest = zero_pose_signal(rec), rest_signal(rec)
            r = personalised(full, full_res, i)
            y = full.observe(rec.values[mask], zero, rest, r["hand_length_mm"], r["gain"])
            self_err.append(np.rad2deg(np.abs(full.joint_filter(r["group"]).run(y) - q)).mean(0))
            by_group["self"][subjects[i].group].append(float(self_err[-1].mean()))
            r = personalised(held_m[i], held_res, i)
            y = held_m[i].observe(rec.values[mask], zero, rest, r["hand_length_mm"], r["gain"])
            non_err.append(np.rad2deg(np.abs(held_m[i].joint_filter(r["group"]).run(y)
                                             - q)).mean(0))
            by_group["non"][subjects[i].group].append(float(non_err[-1].mean()))
        for i, (q, counts, zero, rest, (a, g)) in enumerate(square):
            s = subjects[i]
            r = personalised(held_m[i], held_res, i)
            y = held_m[i].observe(counts, zero, rest, r["hand_length_mm"], r["gain"])
            q_hat = held_m[i].joint_filter(r["group"]).run(y)
            true_tips = fingertip_positions(s.bones * 1e3, s.alpha_abd, s.gamma_roll, q,
                                            s.dip_ratio)
            est_tips = fingertip_positions(r["refined_mm"], a, g, q_hat)
            err = np.linalg.norm(est_tips[:, :2] - true_tips[:, :2], axis=-1).mean()
            tip_err[s.group].append(float(err))
        tips = {g: (float(np.mean(v)) if v else None) for g, v in tip_err.items()}
        by_group = {k: {g: round(float(np.mean(v)), 3) if v else None for g, v in d.items()}
                    for k, d in by_group.items()}
        modes[mode] = {"self": float(np.mean(self_err)), "non": float(np.mean(non_err)),
                       "by_group": by_group,
                       "self_joint": np.mean(self_err, axis=0), "tips": tips, "full": full}
    groups = {i: full_res[i]["group"] for i in range(n)}
    none = {"small": None, "large": None}
    for mode in MODES:  # observations not measured this run (--modes)
        modes.setdefault(mode, {"self": float("nan"), "non": float("nan"),
                                "by_group": {"self": none, "non": none},
                                "self_joint": np.full(len(STRETCH_JOINTS), np.nan),
                                "tips": none})

    # -- per-frame cost: Kalman step + fingertip FK --------------------------------------------
    full = full_counts
    kf = full.joint_filter("large")
    fk = FingertipModel(fin[0], subjects[0].alpha_abd, subjects[0].gamma_roll)
    _, y = _free(*tests[0])
    times = []
    for frame in np.tile(y, (3, 1))[:10000]:
        t0 = time.perf_counter_ns()
        fk.tips(kf.step(frame).tolist())
        times.append(time.perf_counter_ns() - t0)
    p99 = float(np.percentile(times, 99) / 1e3)

    def tips_fmt(mode):
        return " / ".join("-" if t is None else f"{t:.2f}"
                          for t in (modes[mode]["tips"]["small"], modes[mode]["tips"]["large"]))

    def tips_max(mode):
        return max((t for t in modes[mode]["tips"].values() if t is not None),
                   default=float("nan"))

    groups_n = {g: sum(1 for v in groups.values() if v == g) for g in ("small", "large")}
    rows = [
        ("bones, initial (GP), MAE mm", "2.06", f"{bones_init:.2f}"),
        ("bones, refined (Eqs. 6-10 + subject offset), MAE mm", "-8..-16 %",
         f"{bones_ref:.2f} ({100 * (bones_ref / bones_init - 1):+.1f} %)"),
        ("bones, refined (Eqs. 9-10 literal), MAE mm", "", f"{bones_lit:.2f}"),
        ("  refinement step weight (calibration leave-one-out)", "",
         f"{min(weights):.2f}..{max(weights):.2f}"),
        ("joint angles, self-calibration, MAE deg", "3.91 / 4.16 (small / large)",
         f"{modes['counts']['self']:.2f}"),
        ("joint angles, non-calibration, MAE deg", "4.69 / 7.14 (small / large)",
         f"{modes['counts']['non']:.2f}"),
        ("fingertips (thumb, index), mean 3D error mm", "3.24 / 4.02 (small / large)",
         tips_fmt("counts")),
        ("  linearised sensor: joints self / non-cal, deg", "(future work in the seed)",
         f"{modes['linearised']['self']:.2f} / {modes['linearised']['non']:.2f}"),
        ("  linearised sensor: fingertips small / large, mm", "", tips_fmt("linearised")),
        ("  personal gain: joints self / non-cal, deg", "",
         f"{modes['personal']['self']:.2f} / {modes['personal']['non']:.2f}"),
        ("  personal gain: fingertips small / large, mm", "", tips_fmt("personal")),
        ("thumb alpha_abd / gamma_roll sweep, MAE deg", "-",
         f"{off[:, 0].mean():.2f} / {off[:, 1].mean():.2f}"),
        ("per-frame Kalman + FK, p99 us", "-", f"{p99:.1f}"),
    ]
    print(f"Synthetic stretch-glove subjects: {n} (seed {args.seed}), held out one at a time; "
          f"groups {groups_n}. Synthetic figures, not a replication of the seed's experiment.")
    w = max(len(r[0]) for r in rows)
    print(f"{'quantity':<{w}}  {'seed 001':<28}  ours")
    for name, seed, ours in rows:
        print(f"{name:<{w}}  {seed:<28}  {ours}")
    print("refinement error over the session (fraction of samples: MAE mm): "
          + ", ".join(f"{f:.1f}: {m:.3f}" for f, m in zip(trace_fr, trace.mean(axis=0),
                                                           strict=True)))
    print("joint-angle MAE by true hand size (deg, small / large): self-calibration "
          f"{modes['counts']['by_group']['self']['small']} / "
          f"{modes['counts']['by_group']['self']['large']}, non-calibration "
          f"{modes['counts']['by_group']['non']['small']} / "
          f"{modes['counts']['by_group']['non']['large']}")
    per_joint = modes["counts"]["self_joint"]
    print("self-calibration MAE per joint (deg): " + ", ".join(
        f"{j} {e:.1f}" for j, e in zip(STRETCH_JOINTS, per_joint, strict=True)))
    out = {"synthetic": True, "subjects": n, "seed": args.seed,
           "bones_initial_mae_mm": round(bones_init, 3),
           "bones_refined_mae_mm": round(bones_ref, 3),
           "bones_refined_literal_mae_mm": round(bones_lit, 3),
           "refine_weight": [round(min(weights), 3), round(max(weights), 3)],
           "modes": modes_run,
           "joint_self_cal_mae_deg": round(modes["counts"]["self"], 3),
           "joint_non_cal_mae_deg": round(modes["counts"]["non"], 3),
           "joint_mae_by_group_deg": modes["counts"]["by_group"],
           "alpha_mae_deg": round(float(off[:, 0].mean()), 3),
           "gamma_mae_deg": round(float(off[:, 1].mean()), 3),
           "fingertip_mm": modes["counts"]["tips"],
           **{m: {"joint_self_cal_mae_deg": round(modes[m]["self"], 3),
                  "joint_non_cal_mae_deg": round(modes[m]["non"], 3),
                  "fingertip_mm": modes[m]["tips"]} for m in MODES if m != "counts"},
           "per_frame_p99_us": round(p99, 2),
           "goals_met": {"bones_initial": bones_init <= 2.06,
                         "bones_refined": bones_ref < bones_init,
                         "joints_self_cal": (modes["counts"]["self"] <= 4.16
                                             if "counts" in modes_run else None),
                         "fingertips_counts": (tips_max("counts") <= 4.0
                                               if "counts" in modes_run else None),
                         "fingertips_personal": (tips_max("personal") <= 4.0
                                                 if "personal" in modes_run else None),
                         "p99": p99 <= 100.0},
           "seconds": round(time.perf_counter() - t_start, 1)}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
