"""Static hand geometry in a .rrd: our path (URDF visuals → Mesh3D per link) vs rerun.urdf.

Logs the human hand, the BH3 and the SAH both ways into fresh files, best of three, and
reports wall time and file size. Ends with one JSON line.
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import rerun as rr
import rerun.urdf as rerun_urdf

from graspsim.hands import load_hand
from graspsim.log.rerun_writer import RerunWriter

HANDS = ("human", "bh3", "sah")


def own_path(hands, path: Path) -> float:
    t0 = time.perf_counter()
    writer = RerunWriter(path)
    for hand in hands:
        writer.add_hand(hand.name, hand.urdf_path)
    writer.close()
    return time.perf_counter() - t0


def rerun_path(hands, path: Path) -> float:
    t0 = time.perf_counter()
    rec = rr.RecordingStream("graspsim")
    rec.save(path)
    for hand in hands:
        tree = rerun_urdf.UrdfTree.from_file_path(hand.urdf_path, frame_prefix=f"{hand.name}/")
        tree.log_urdf_to_recording(rec)
    rec.flush()
    rec.disconnect()
    return time.perf_counter() - t0


def main() -> None:
    hands = [load_hand(h) for h in HANDS]
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, run in (("own", own_path), ("rerun_urdf", rerun_path)):
            path = Path(tmp) / f"{label}.rrd"
            seconds = min(run(hands, path) for _ in range(3))
            out[label] = {"ms": round(seconds * 1000, 1), "kib": path.stat().st_size // 1024}
            print(f"{label:<11} {out[label]['ms']:7.1f} ms  {out[label]['kib']:6d} KiB")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
