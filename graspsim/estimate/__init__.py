"""Human joint-angle estimation from glove readings."""

from graspsim.estimate.pose import HumanPoseCompleter

__all__ = ["HumanPoseCompleter"]
