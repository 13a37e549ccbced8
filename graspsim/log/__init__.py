"""Logging: rerun recordings (.rrd) and mp4 video of grasp sessions."""

from graspsim.log.rerun_sink import RerunSink
from graspsim.log.video import VideoWriter

__all__ = ["RerunSink", "VideoWriter"]
