"""Approach offsets of an imported hand: where a wrapped object sits in the palm frame.

The planner's default rule (``graspsim.sim.planner.APPROACH``) puts a wrapped object against
the palm at the centre of the loop the closed fingers make, without the thumb. A hand whose
fingers curl tight (several joints coupled 1:1) or whose thumb closes from far down the palm
then meets the object with its finger bases or not at all. The inferred offset puts the
object's centre where the fingertips close together: the centroid of the closed posture's
fingertips of every finger that moves (the thumb included), in the palm frame (x: out of the
palm, the palm's standoff from the object's centre; y: across the palm; z: along the
fingers). ``refine.py`` tries it with the kept posture against the default rule and keeps it
only where it holds more often.
"""

from __future__ import annotations

import numpy as np

from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.spec import HandSpec

#: grasp types that wrap the object against the palm (the offset is tried for these)
WRAP_TYPES = ("power", "cylindrical")
#: m: offsets are written to this precision
DIGITS = 4


def closed_tips(spec: HandSpec, preshape: dict, closed: dict) -> np.ndarray:
    """(k, 3) palm-frame fingertips at the closed posture of the fingers that move."""
    from graspsim.sim.planner import moving_fingers

    kin = HandKinematics(spec)
    palm_from_link = np.linalg.inv(kin.palm_frame())
    poses = kin.link_poses(spec.expand(closed))
    tips = np.array([(palm_from_link @ poses[f.tip_link] @ [*f.tip_point, 1.0])[:3]
                     for f in spec.fingers])
    return tips[moving_fingers(spec, preshape, closed)]


def wrap_offset(spec: HandSpec, preshape: dict, closed: dict) -> tuple[float, float, float]:
    """The palm-frame point (m) where the closed fingertips meet: the object's centre there."""
    centre = closed_tips(spec, preshape, closed).mean(axis=0)
    return tuple(float(round(v, DIGITS)) + 0.0 for v in centre)


OFFSET_HOW = ("offset: where the closed fingertips meet (their centroid in the palm frame, "
              "thumb included)")
