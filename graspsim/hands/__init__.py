"""Hands as data: hand.yaml specs, the URDF writer, numpy kinematics, the parametric human hand."""

from graspsim.hands.loader import list_hands, load_hand, parse_spec
from graspsim.hands.spec import Coupling, FingerSpec, GraspPosture, HandSpec, JointSpec, LinkSpec

__all__ = [
    "Coupling",
    "FingerSpec",
    "GraspPosture",
    "HandSpec",
    "JointSpec",
    "LinkSpec",
    "list_hands",
    "load_hand",
    "parse_spec",
]
