"""First-guess postures of an imported hand from its joint roles (no simulator).

Each flexion joint moves from its open value (0 clipped into its limits) toward its closing
limit by a fraction of that range; abduction joints stay at their open value; the thumb's roll
and abduction joints take their opposed values (``roles.HandFrame.opposition``) except in a
hook grip, where the thumb stays out of the way. The fractions per grasp type follow the
design table (graspsim design, "The five grasp types"): a power grasp closes the whole hand
far, a cylindrical grasp a little less, a hook curls the distal joints with the proximal ones
near straight, a lateral pinch curls the fingers and closes the thumb onto the index, a chuck
closes thumb, index and middle part way with the other fingers tucked in.
"""

from __future__ import annotations

from graspsim.handimport.roles import HandFrame
from graspsim.types import GRASP_TYPES

#: grasp type -> (pre-shape, closed) fractions of the closing range, per part of the hand:
#: (thumb proximal, thumb distal, finger proximal, finger distal, tucked fingers)
FRACTIONS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "power": ((0.1, 0.05, 0.1, 0.05, 0.1), (0.6, 0.45, 0.78, 0.55, 0.78)),
    "cylindrical": ((0.1, 0.1, 0.1, 0.1, 0.1), (0.55, 0.55, 0.66, 0.66, 0.66)),
    "hook": ((0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.22, 0.78, 0.78)),
    "lateral_pinch": ((0.1, 0.0, 0.66, 0.66, 0.75), (0.45, 0.22, 0.7, 0.66, 0.8)),
    "chuck": ((0.22, 0.17, 0.28, 0.22, 0.8), (0.45, 0.33, 0.5, 0.4, 0.8)),
}
#: non-thumb fingers that take part in a chuck grip (the rest are tucked in)
CHUCK_FINGERS = ("index", "middle")


def _value(frame: HandFrame, joint: str, fraction: float) -> float:
    j = frame.spec.joint(joint)
    open_ = min(max(0.0, j.lower), j.upper)
    end = j.upper if frame.roles[joint].sign > 0 else j.lower
    return float(open_ + fraction * (end - open_))


def _open(frame: HandFrame, joint: str) -> float:
    j = frame.spec.joint(joint)
    return float(min(max(0.0, j.lower), j.upper))


def posture(frame: HandFrame, grasp_type: str, stage: int) -> dict[str, float]:
    """The pre-shape (stage 0) or closed posture (stage 1) of a grasp type, over every
    independent joint (radians)."""
    spec = frame.spec
    fractions = FRACTIONS[grasp_type][stage]
    out = {n: _open(frame, n) for n in spec.independent_joints}
    for finger in spec.fingers:
        is_thumb = finger.name == frame.thumb
        flex = [n for n in finger.joints if frame.roles[n].role == "flexion"]
        tucked = (not is_thumb and grasp_type == "chuck" and finger.name not in CHUCK_FINGERS)
        for i, name in enumerate(flex):
            if name in spec.couplings:
                continue
            if tucked:
                f = fractions[4]
            elif is_thumb:
                f = fractions[0] if i == 0 else fractions[1]
            else:
                f = fractions[2] if i == 0 else fractions[3]
            out[name] = _value(frame, name, f)
        if is_thumb and grasp_type != "hook":
            for name, value in frame.opposition.items():
                out[name] = value
    return out


def first_guesses(frame: HandFrame, grasp_types=GRASP_TYPES) -> dict[str, tuple[dict, dict]]:
    """(pre-shape, closed) of each grasp type from the roles alone."""
    return {g: (posture(frame, g, 0), posture(frame, g, 1)) for g in grasp_types}


def named_poses(frame: HandFrame) -> dict[str, dict[str, float]]:
    """The hand.yaml poses: zero, open (everything at its open value) and closed (a fist,
    the power grasp's closed posture)."""
    spec = frame.spec
    opened = {n: _open(frame, n) for n in spec.independent_joints}
    return {"zero": {}, "open": opened, "closed": posture(frame, "power", 1)}


def alternatives(frame: HandFrame) -> dict[str, list[tuple[str, dict, dict]]]:
    """Other first guesses per grasp type, tried beside the first guess (refine.py).

    A key pinch with a thumb that rolls: the fingers curled (proximal 0.6, distal 0.8 of
    their range), the thumb a straight post (proximal 0.47, distal open) that rolls from a
    third of the way to opposition onto the side of the index.
    """
    spec = frame.spec
    thumb = next((f for f in spec.fingers if f.name == frame.thumb), None)
    rolls = [n for n in (thumb.joints if thumb else ()) if frame.roles[n].role == "roll"
             and n in frame.opposition]
    if not rolls:
        return {}
    pre = {n: _open(frame, n) for n in spec.independent_joints}
    for finger in spec.fingers:
        flex = [n for n in finger.joints if frame.roles[n].role == "flexion"
                and n not in spec.couplings]
        for i, name in enumerate(flex):
            if finger is thumb:
                pre[name] = _value(frame, name, 0.47 if i == 0 else 0.0)
            else:
                pre[name] = _value(frame, name, 0.6 if i == 0 else 0.8)
    closed = dict(pre)
    for name in rolls:
        start = _open(frame, name)
        pre[name] = start + (frame.opposition[name] - start) / 3.0
        closed[name] = start + 5.0 * (frame.opposition[name] - start) / 6.0
    return {"lateral_pinch": [("a key pinch rolling the straight thumb onto the index",
                               pre, closed)]}
