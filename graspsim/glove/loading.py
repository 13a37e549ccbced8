"""A recording with its calibration, found by one rule: beside the file or up to two folders up."""

from __future__ import annotations

import os
from pathlib import Path

from graspsim.errors import RecordingError

#: File name of a subject's calibration beside (or above) its recordings.
CALIBRATION_NAME = "calibration.yaml"


def find_calibration(path: str | os.PathLike) -> Path | None:
    """The ``calibration.yaml`` beside a recording file (or in its parent folders, two up)."""
    p = Path(path).resolve()
    for folder in (p.parent, p.parent.parent, p.parent.parent.parent):
        candidate = folder / CALIBRATION_NAME
        if candidate.is_file():
            return candidate
    return None


def load_recording_with_calibration(path: str | os.PathLike, column_map=None,
                                    calibration_path: str | os.PathLike | None = None,
                                    allow_out_of_range: bool = False):
    """(recording, calibration or None): the calibration given, else found beside the file.

    A calibration is loaded only for raw recordings; raw values with none found raise.
    """
    from graspsim.glove.calibration import Calibration
    from graspsim.glove.recording_io import read_recording

    p = Path(path)
    if not p.exists():
        raise RecordingError(f"{p}: no such recording")
    rec = read_recording(p, column_map=column_map, allow_out_of_range=allow_out_of_range)
    if rec.units != "raw":
        return rec, None
    cal_path = Path(calibration_path) if calibration_path else find_calibration(p)
    if cal_path is None or not cal_path.exists():
        where = cal_path or f"no {CALIBRATION_NAME} beside it or up to two folders up"
        raise RecordingError(f"{p}: raw values and no calibration ({where}; give --calibration)")
    return rec, Calibration.load(cal_path)
