"""Grasp recognition through an emulated stretch glove (pty, Kalman angles, synergy rule).

Four emulated wearers each perform the five grasp types once; the pipeline's online
segmenter and the CyberGlove-trained classifier see the Kalman joint angles mapped onto the
human hand. Synthetic and optimistic: the wearers perform the CyberGlove generator's grasp
postures. Prints per grasp and a final JSON line. Run: .venv/bin/python bench/stretch_pipeline.py
"""

from __future__ import annotations

import json
import time

from graspsim.classify.store import load_model
from graspsim.pipeline import Session, SessionConfig
from graspsim.pipeline.stretch_source import open_stretch_source


def main(seeds=range(4)) -> int:
    model = load_model("default")
    right = total = 0
    start = time.perf_counter()
    for seed in seeds:
        src = open_stretch_source("emulate", seed=seed, speed=6.0)
        with Session(SessionConfig(hands=("bh3",), seed=seed), model) as session:
            events = session.run_source(src)
        for e in events:
            total += 1
            right += int(e.prediction.label == e.true_label)
            print(f"wearer {seed}: {e.true_label:>14} -> {e.prediction.label}")
    expected = 5 * len(seeds)
    print(f"found {total} of {expected} grasps; recognised {right}")
    print(json.dumps({"synthetic": True, "grasps_expected": expected, "grasps_found": total,
                      "recognised": right, "seconds": round(time.perf_counter() - start, 1)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
