"""The guided PMD session: group by group, tell the person what to move, count the frames
that differ from the last counted one (the thinning rule of ``pmd.protocol``) and write one
graspsim CSV per group with the group id and protocol parameters in its metadata.

Frames are read from a serial CyberGlove or from an emulated one on a pseudo-terminal that
plays a synthetic subject doing each group (``--source emulate``).
"""

from __future__ import annotations

import itertools
import shutil
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TextIO

import numpy as np

from graspsim.errors import GloveError, GraspSimError
from graspsim.glove.calibration import Calibration
from graspsim.glove.recording_io import RecordingWriter
from graspsim.pmd.protocol import (
    JOINT_GROUPS,
    SESSION_PARAMS,
    THIN_COUNTS,
    JointGroup,
    ProtocolParams,
    Thinner,
    group_sizes,
)
from graspsim.pmd.synthetic import group_filename, group_meta
from graspsim.types import GloveFrame

GroupFrames = Callable[[JointGroup], Iterator[GloveFrame]]


def _check_outputs(out_dir: Path, groups: tuple[JointGroup, ...], force: bool) -> None:
    existing = [out_dir / group_filename(g.id) for g in groups
                if (out_dir / group_filename(g.id)).exists()]
    if existing and not force:
        raise GraspSimError(f"{existing[0]}: exists ({len(existing)} group files in {out_dir}); "
                            "use --force to overwrite")


def record_group(frames: Iterator[GloveFrame], grp: JointGroup, target: int, path: Path,
                 params: ProtocolParams, calibration: Calibration | None,
                 meta: dict | None = None, progress: TextIO | None = None,
                 rate_hz: float | None = None) -> dict:
    """Read frames until ``target`` of them count; write those (raw) to ``path``."""
    thinner = Thinner(params.thin_deg if calibration is not None else THIN_COUNTS)
    writer = None
    live = progress is not None and progress.isatty()
    start = time.monotonic()
    try:
        for frame in frames:
            if writer is None:
                writer = RecordingWriter(path, frame.channels, units="raw", rate_hz=rate_hz,
                                         meta={**(meta or {}), **group_meta(grp, target, params)})
            values = (np.rad2deg(calibration.apply(frame.values, frame.channels))
                      if calibration is not None else frame.values)
            if not thinner.accept(values):
                continue
            writer.write_frame(frame.time, frame.values)
            if live and (thinner.kept % 10 == 0 or thinner.kept == target):
                progress.write(f"\r  {target - thinner.kept:5d} samples still needed ")
                progress.flush()
            if thinner.kept >= target:
                break
    finally:
        if writer is not None:
            writer.close()
        close = getattr(frames, "close", None)
        if close is not None:
            close()  # releases the glove/emulator behind a generator
    if live:
        progress.write("\n")
    if thinner.kept < target:
        raise GloveError(f"{path}: the glove stream ended after {thinner.kept} of {target} "
                         f"samples of group {grp.id} ({grp.label}); the file keeps them")
    return {"group": grp.id, "samples": thinner.kept, "frames_read": thinner.seen,
            "seconds": round(time.monotonic() - start, 3), "file": str(path)}


def record_session(group_frames: GroupFrames, out_dir: str | Path,
                   params: ProtocolParams = SESSION_PARAMS,
                   groups: tuple[JointGroup, ...] = JOINT_GROUPS,
                   calibration: Calibration | None = None, meta: dict | None = None,
                   wait: Callable[[JointGroup], None] | None = None,
                   out: TextIO | None = None, force: bool = False,
                   rate_hz: float | None = None) -> dict:
    """Record every group in turn: prompt, then count frames from ``group_frames(group)``."""
    out_dir = Path(out_dir)
    _check_outputs(out_dir, groups, force)
    out_dir.mkdir(parents=True, exist_ok=True)
    sizes = group_sizes(params)
    results = []
    for k, grp in enumerate(groups, start=1):
        if out is not None:
            out.write(f"group {grp.id} ({k}/{len(groups)}): {grp.instruction} "
                      f"- {sizes[grp.id]} samples\n")
            out.flush()
        if wait is not None:
            wait(grp)
        results.append(record_group(group_frames(grp), grp, sizes[grp.id],
                                    out_dir / group_filename(grp.id), params, calibration,
                                    meta, out, rate_hz))
        if out is not None:
            r = results[-1]
            out.write(f"  group {grp.id}: {r['samples']} samples from {r['frames_read']} frames "
                      f"in {r['seconds']:.1f} s\n")
    return {"output": str(out_dir), "groups": results,
            "samples": sum(r["samples"] for r in results), "protocol": params.to_dict()}


def serial_session(port: str, out_dir: str | Path, params: ProtocolParams,
                   groups: tuple[JointGroup, ...], calibration: str | None = None,
                   baud: int = 115200, rate_hz: float | None = 100.0, interactive: bool = True,
                   out: TextIO | None = sys.stderr, force: bool = False) -> dict:
    """A guided session on a live glove; waits for Enter before each group when interactive."""
    from graspsim.glove.serial_glove import SerialGlove

    cal = Calibration.load(calibration) if calibration else None
    with SerialGlove(port, baud=baud, rate_hz=rate_hz) as glove:
        def frames(_grp: JointGroup) -> Iterator[GloveFrame]:
            glove.start_stream()
            try:
                yield from glove
            finally:
                glove.stop_stream()

        glove.stop_stream()

        def wait(grp: JointGroup) -> None:
            input(f"  ready? press Enter, then {grp.instruction} ")

        info = record_session(frames, out_dir, params, groups, cal, {"port": port},
                              wait if interactive else None, out, force, rate_hz)
    if calibration:
        target = Path(out_dir) / "calibration.yaml"
        if Path(calibration).resolve() != target.resolve():
            shutil.copyfile(calibration, target)
    return info


def emulated_session(out_dir: str | Path, params: ProtocolParams,
                     groups: tuple[JointGroup, ...], seed: int = 0, rate_hz: float = 100.0,
                     speed: float = 1.0, out: TextIO | None = sys.stderr,
                     force: bool = False) -> dict:
    """A guided session over an emulated glove (pty) playing a synthetic subject per group.

    ``speed`` > 1 streams the ``rate_hz`` data faster than real time (tests).
    """
    from graspsim.glove.emulator import GloveEmulator
    from graspsim.glove.serial_glove import SerialGlove
    from graspsim.pmd.synthetic import group_stream, make_pmd_subject

    rng = np.random.default_rng(seed)
    subject = make_pmd_subject("emulated", rng)
    cal = subject.subject.sensor.true_calibration()
    sizes = group_sizes(params)

    def frames(grp: JointGroup) -> Iterator[GloveFrame]:
        values = group_stream(subject, grp, sizes[grp.id], params, rng, rate_hz)
        with GloveEmulator(values, sensors=22, rate_hz=rate_hz * speed, rng=rng) as emu:
            with SerialGlove(emu.port, rate_hz=rate_hz * speed) as glove:
                yield from itertools.islice(glove, len(values))  # one pass: the emulator loops

    info = record_session(frames, out_dir, params, groups, cal,
                          {"subject": subject.name, "source": "emulate", "seed": seed},
                          None, out, force, rate_hz)
    cal.save(Path(out_dir) / "calibration.yaml")
    return info
