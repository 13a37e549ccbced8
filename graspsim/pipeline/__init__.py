"""The glove-to-trial pipeline: events and sinks, glove sources, session, runner, report, demo."""

from graspsim.log.events import GraspEvent, HandOutcome, Sink
from graspsim.pipeline.session import Session, SessionConfig, build_mappings

__all__ = ["GraspEvent", "HandOutcome", "Session", "SessionConfig", "Sink", "build_mappings"]
