"""PMD (seed 000): fit time on the shipped session, report time, one-posture projection.

Fits the SAH basis from recordings/pmd (as `graspsim pmd fit`), writes the full report
(as `graspsim pmd report`, held-out = the 400 shipped grasp recordings) into a temporary
folder, then times one posture at a time: h → 3-PMD coordinates, and h → 3-PMD → clipped
to the 90 % box → joints (what `--mapping pmd:3` would do per frame; the hand's
``expand`` applies the joint limits afterwards, as for the direct mapping). Ends with one JSON line.
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import numpy as np

from graspsim.assets import data_dir
from graspsim.hands import load_hand
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.fit import fit_basis, load_samples
from graspsim.pmd.report import write_report

N_CALLS = 20000


def _percentiles(fn, postures: np.ndarray) -> tuple[float, float]:
    for h in postures[:200]:
        fn(h)  # warm-up
    times = np.empty(N_CALLS)
    clock = time.perf_counter_ns
    for i in range(N_CALLS):
        h = postures[i % len(postures)]
        t0 = clock()
        fn(h)
        times[i] = clock() - t0
    return float(np.percentile(times, 50) / 1e3), float(np.percentile(times, 99) / 1e3)


def main() -> None:
    mapping = compile_mapping(load_hand("sah"))
    session = data_dir("recordings") / "pmd"
    t0 = time.perf_counter()
    samples = load_samples([session], mapping.source_names)
    t_read = time.perf_counter() - t0
    basis = fit_basis(mapping, samples)
    t_fit = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        info = write_report(basis, Path(tmp) / "report")
        t_report = time.perf_counter() - t0
    postures = np.ascontiguousarray(basis.samples[:2000].astype(float))
    coords = basis.projector(3).coordinates
    boxed = basis.projector(3, clip_to_box=True)
    p50_q, p99_q = _percentiles(coords, postures)
    p50_b, p99_b = _percentiles(boxed, postures)
    # the session's per-frame mapping step, glove angles -> SAH joint targets
    from graspsim.pmd.teleop import PmdMapping

    human = np.ascontiguousarray(samples.human[:2000])
    pmd3 = PmdMapping(mapping, basis, 3)
    p50_d, p99_d = _percentiles(mapping.full, human)
    p50_p, p99_p = _percentiles(pmd3.full, human)
    print(f"fit on the shipped session ({basis.samples_read} samples, {len(samples.sources)} "
          f"files): {t_fit:.2f} s (reading + calibrating {t_read:.2f} s)")
    print(f"report ({info['heldout_files']} held-out recordings, {len(info['figures'])} "
          f"figures): {t_report:.2f} s")
    print(f"one posture -> 3-PMD coordinates: p50 {p50_q:.2f} us, p99 {p99_q:.2f} us")
    print(f"one posture -> 3-PMD, 90 % box -> joints: p50 {p50_b:.2f} us, "
          f"p99 {p99_b:.2f} us (goal p99 <= 5 us)")
    print(f"glove angles -> SAH joint targets per frame: direct p50 {p50_d:.2f} us, p99 "
          f"{p99_d:.2f} us; --mapping pmd:3 p50 {p50_p:.2f} us, p99 {p99_p:.2f} us")
    print(f"3 PMDs hold {100 * info['explained_3']:.2f} % of the variance (seed 000: 70.54 %)")
    print(json.dumps({"fit_s": round(t_fit, 3), "report_s": round(t_report, 2),
                      "project_p50_us": round(p50_q, 3), "project_p99_us": round(p99_q, 3),
                      "project_box_p50_us": round(p50_b, 3),
                      "project_box_p99_us": round(p99_b, 3),
                      "map_direct_p50_us": round(p50_d, 3), "map_direct_p99_us": round(p99_d, 3),
                      "map_pmd3_p50_us": round(p50_p, 3), "map_pmd3_p99_us": round(p99_p, 3),
                      "goal_p99_us": 5.0, "met": p99_b <= 5.0,
                      "explained_3": info["explained_3"], "angles": info["angles"]}))


if __name__ == "__main__":
    main()
