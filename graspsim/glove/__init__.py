"""Glove input: layouts, record parser, serial driver, emulator, recordings, calibration.

Public API (contracts.md, "Glove recordings")::

    read_recording(path, column_map=None, lenient=False) -> Recording
    write_recording(rec, path)
    Calibration.load(path).apply(values_raw) -> radians
"""

from graspsim.glove.calibration import Calibration
from graspsim.glove.layouts import CYBERGLOVE18, CYBERGLOVE22, Layout, get_layout
from graspsim.glove.protocol import RecordParser
from graspsim.glove.recording_io import RecordingWriter, read_recording, summarize, write_recording
from graspsim.glove.source import GloveSource, RecordingSource

__all__ = [
    "CYBERGLOVE18", "CYBERGLOVE22", "Calibration", "GloveSource", "Layout", "RecordParser",
    "RecordingSource", "RecordingWriter",
    "get_layout", "read_recording", "summarize", "write_recording",
]
