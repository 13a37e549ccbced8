"""Logging: the rerun sink of session events (log/events.py), the .rrd writer, and mp4 video."""

from graspsim.log.rerun_sink import RerunSink
from graspsim.log.rerun_writer import RerunWriter
from graspsim.log.video import VideoWriter

__all__ = ["RerunSink", "RerunWriter", "VideoWriter"]
