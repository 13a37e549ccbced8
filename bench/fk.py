"""FK throughput per hand: numpy batch vs PyBullet (resetJointState + getLinkStates).

Both run in the same process on the same random configurations; the ratio is what to compare.
Also reports the largest position/angle disagreement between the two. Ends with one JSON line.
"""

from __future__ import annotations

import json
import time

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.hands import list_hands, load_hand
from graspsim.hands.kinematics import HandKinematics
from graspsim.sim.bullet import pybullet
from graspsim.sim.inspect import LoadedHand

N = 2000


def bench_hand(name: str, rng: np.random.Generator) -> dict:
    hand = load_hand(name)
    q = rng.uniform(hand.lower, hand.upper, size=(N, len(hand.joint_names)))
    kin = HandKinematics(hand)
    kin.link_poses(q[:10])  # warm-up
    t0 = time.perf_counter()
    poses = kin.link_poses(q)
    t_np = time.perf_counter() - t0
    with LoadedHand(hand) as loaded:
        idx = list(range(len(loaded.joint_info)))
        body, client = loaded.body, loaded.client
        frames = []
        t0 = time.perf_counter()
        for row in q:
            for j, v in zip(loaded.joint_index, row, strict=True):
                pybullet.resetJointState(body, j, float(v), physicsClientId=client)
            frames.append(pybullet.getLinkStates(body, idx, computeForwardKinematics=True,
                                                 physicsClientId=client))
        t_pb = time.perf_counter() - t0
        names = {i: n for n, i in loaded.link_index.items() if i >= 0}
    pos_err = ang_err = 0.0
    for i, link in names.items():
        p = np.array([f[i][4] for f in frames])
        quat = np.array([f[i][5] for f in frames])
        pos_err = max(pos_err, float(np.abs(poses[link][:, :3, 3] - p).max()))
        rel = Rotation.from_matrix(poses[link][:, :3, :3]).inv() * Rotation.from_quat(quat)
        ang_err = max(ang_err, float(rel.magnitude().max()))
    return {"hand": name, "joints": len(hand.joint_names), "configs": N,
            "numpy_per_s": N / t_np, "pybullet_per_s": N / t_pb, "ratio": t_pb / t_np,
            "max_pos_err_m": pos_err, "max_ang_err_rad": ang_err}


def main() -> None:
    rng = np.random.default_rng(0)
    rows = [bench_hand(name, rng) for name in list_hands()]
    print(f"{'hand':<10} {'joints':>6} {'numpy cfg/s':>12} {'pybullet cfg/s':>15} {'ratio':>7}"
          f" {'max pos err':>12} {'max ang err':>12}")
    for r in rows:
        print(f"{r['hand']:<10} {r['joints']:>6} {r['numpy_per_s']:>12.0f} "
              f"{r['pybullet_per_s']:>15.0f} {r['ratio']:>6.1f}x {r['max_pos_err_m']:>12.2e} "
              f"{r['max_ang_err_rad']:>12.2e}")
    print(json.dumps({"bench": "fk", "configs": N, "hands": rows}))


if __name__ == "__main__":
    main()
