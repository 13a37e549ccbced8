"""Default grasp plans per grasp type, so trials run without a caller-given hand pose.

A plan is the pre-shape, the closed posture and the palm pose at the end of the approach,
plus the approach direction and stand-off. The per-type choices live in the ``APPROACH``
table below; everything else is derived from the hand's pre-shape geometry (numpy forward
kinematics, graspsim.hands.kinematics) and the object's mesh at its resting pose, in the
object's own axes (graspsim.scene.geometry), so no simulator is needed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import SimulationError, UnknownNameError
from graspsim.hands.kinematics import HandKinematics
from graspsim.scene.geometry import rest_geometry
from graspsim.types import GRASP_TYPES


@dataclass(frozen=True)
class ApproachRule:
    """How one grasp type approaches an object.

    side: ``top`` (move along -z), ``side`` (horizontal, across the object's long axis) or
      ``auto`` (side for objects taller than wide, else top).
    orient: ``spread_long`` (the line of finger bases along the object's long axis),
      ``spread_thin`` (that line along the object's thinnest horizontal axis: a key pinch of
      a standing plate between the thumb and the side of the index),
      ``fingers_down`` (open fingers point down), ``squeeze_thin`` (thumb-to-fingers line
      along the object's thinnest horizontal axis), ``palm_up`` (palm facing up, fingers
      pointing across the object's long axis: a hook from below, e.g. under a bar).
    reach: ``palm`` (palm frame stops ``clearance`` short of the object's surface) or
      ``tips`` (pre-shape fingertip centroid at the target point, ``clearance`` beyond it).
    along_fingers: for ``palm`` reach, 0.5 puts the target at the centre of the loop the
      closed fingers make (``tips`` reach: midway between thumb and fingers).
    target: ``com`` (the object's centroid across the approach, its middle along it) or ``top``
      (``top_depth`` below the object's top, capped at half height, over its middle). Axes,
      extents and centroid are the object's own (graspsim.scene.geometry), not its file's.
    offset: when given, the palm-frame point (m) where the target point ends up, instead of
      the ``reach`` derivation.
    flip: turn the hand 180 deg about the approach direction.
    tilt: radians the hand is pitched about its spread line (the approach keeps its direction).
    move: ``approach`` (the hand moves in along the approach direction), ``down`` (it comes
      down from above onto its final pose) or ``fingers`` (it moves along its pointing
      fingers, e.g. sliding them under a bar).

    A hand overrides any field per grasp type with an ``approach:`` entry in its hand.yaml
    grasp section (HandSpec.grasps[type].approach).
    """

    side: str
    orient: str
    reach: str
    clearance: float
    along_fingers: float = 0.5
    target: str = "com"
    top_depth: float = 0.0
    standoff: float = 0.05
    offset: tuple[float, float, float] | None = None
    flip: bool = False
    tilt: float = 0.0
    move: str = "approach"


#: The per-grasp-type table (tuned with ``graspsim trial`` on the shipped hands and objects).
APPROACH: dict[str, ApproachRule] = {
    "hook": ApproachRule("side", "fingers_down", "palm", 0.03, along_fingers=0.6,
                         target="top", top_depth=0.012),
    "power": ApproachRule("auto", "spread_long", "palm", 0.004),
    "cylindrical": ApproachRule("side", "spread_long", "palm", 0.004),
    "lateral_pinch": ApproachRule("top", "squeeze_thin", "tips", 0.0, target="top",
                                  top_depth=0.015),
    "chuck": ApproachRule("top", "squeeze_thin", "tips", 0.0, target="top", top_depth=0.015),
}


@dataclass(frozen=True)
class GraspPlan:
    """Postures over independent joints and the palm pose where the approach ends."""

    preshape: dict[str, float]
    closed: dict[str, float]
    palm_position: np.ndarray  # world xyz of the palm frame at the end of the approach
    palm_orientation: np.ndarray  # quaternion xyzw
    approach: np.ndarray  # unit world direction the palm moves in during the approach
    standoff: float  # m the approach starts back from palm_position
    #: s over which the joint targets sweep from the pre-shape to ``closed`` in step, so that
    #: every finger reaches the object at about the same time (searched plans); 0: targets
    #: jump to ``closed`` at once and each finger closes at its own speed (rule plans)
    sweep_time: float = 0.0
    #: after the close: ``position`` (targets pushed past the stall at full torque, the rule
    #: plans were tuned with it) or ``force`` (sim/grip.py: torque-capped at the grip force)
    grip: str = "position"

    def start_position(self) -> np.ndarray:
        """Palm position where the approach starts."""
        return self.palm_position - self.approach * self.standoff


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        raise SimulationError("degenerate direction while planning a grasp")
    return v / n


def _align(a: np.ndarray, v: np.ndarray, d: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Rotation matrix taking palm vector a to world d and v (made orthogonal to a) toward t."""
    a, d = _unit(a), _unit(d)
    v = v - a * (v @ a)
    t = t - d * (t @ d)
    if np.linalg.norm(t) < 1e-6:  # any perpendicular
        t = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    v, t = _unit(v), _unit(t)
    palm = np.column_stack([a, v, np.cross(a, v)])
    world = np.column_stack([d, t, np.cross(d, t)])
    return world @ palm.T


def moving_fingers(hand, preshape: dict, closed: dict) -> list[int]:
    """Indices of fingers whose joints move between pre-shape and closed posture."""
    q0, q1 = hand.expand(preshape), hand.expand(closed)
    moved = []
    for k, finger in enumerate(hand.fingers):
        idx = [hand.joint_names.index(j) for j in finger.joints if j in hand.joint_names]
        if idx and np.max(np.abs(q1[idx] - q0[idx])) > 0.05:
            moved.append(k)
    return moved or list(range(len(hand.fingers)))


def _thumb_index(hand) -> int:
    for k, finger in enumerate(hand.fingers):
        if "thumb" in finger.name.lower():
            return k
    return 0


def default_postures(hand, grasp_type: str) -> tuple[dict, dict]:
    """Pre-shape and closed posture of a grasp type from the hand spec."""
    if grasp_type not in GRASP_TYPES:
        raise UnknownNameError("grasp type", grasp_type, GRASP_TYPES)
    posture = hand.grasps.get(grasp_type)
    if posture is None:
        raise UnknownNameError(f"grasp type of hand {hand.name}", grasp_type, list(hand.grasps))
    return dict(posture.preshape), dict(posture.closed)


def approach_rule(hand, grasp_type: str) -> ApproachRule:
    """The approach rule of a grasp type with the hand's per-grasp overrides applied."""
    if grasp_type not in APPROACH:
        raise UnknownNameError("grasp type", grasp_type, GRASP_TYPES)
    posture = hand.grasps.get(grasp_type)
    overrides = dict(getattr(posture, "approach", None) or {})
    if "offset" in overrides:
        overrides["offset"] = tuple(float(v) for v in overrides["offset"])
    return replace(APPROACH[grasp_type], **overrides)


def plan_grasp(world, grasp_type: str, preshape: dict | None = None,
               closed: dict | None = None) -> GraspPlan:
    """The rule plan for the world's hand and object (``rule_plan``; the world is not moved)."""
    return rule_plan(world.hand, world.object, grasp_type, preshape, closed)


@dataclass(frozen=True)
class _HandShape:
    """What the rule reads from the hand, in its palm frame (at the pre-shape unless named)."""

    tips: np.ndarray  # (n_fingers, 3) pre-shape fingertips
    loops: np.ndarray  # (n_fingers, 3) closed: mean of a finger's joint child links and tip
    fingers: list[int]  # the fingers that move between pre-shape and closed posture
    thumb: int
    others: list[int]  # moving fingers but the thumb (all but the thumb if only it moves)
    approach: np.ndarray  # a: the hand's approach axis
    reach: np.ndarray  # f: the direction the pre-shaped fingers reach out in, normal to a
    spread: np.ndarray  # w = a x f: the line the finger bases spread along
    squeeze: np.ndarray  # from the thumb tip to the other moving tips (pre-shape)


def _hand_shape(hand, preshape: dict, closed: dict) -> _HandShape:
    """The hand's geometry in its palm frame from the numpy kinematics."""
    kin = HandKinematics(hand)
    palm_from_link = np.linalg.inv(kin.palm_frame())

    def poses(posture: dict) -> dict[str, np.ndarray]:
        return {n: palm_from_link @ m for n, m in kin.link_poses(hand.expand(posture)).items()}

    def tips_of(link_poses: dict[str, np.ndarray]) -> np.ndarray:
        return np.array([(link_poses[f.tip_link] @ [*f.tip_point, 1.0])[:3]
                         for f in hand.fingers])

    # link frames (URDF link origins), as pybullet's getLinkState reports them
    shut = poses(closed)
    closed_tips = tips_of(shut)
    loops = np.array([np.mean([shut[hand.joint(j).child][:3, 3] for j in f.joints]
                              + [closed_tips[k]], axis=0) for k, f in enumerate(hand.fingers)])
    fingers = moving_fingers(hand, preshape, closed)
    thumb = _thumb_index(hand)
    tips = tips_of(poses(preshape))
    if fingers == [thumb]:  # only the thumb closes (a key pinch): where the straight fingers point
        straight = tips_of(poses(hand.poses["zero"]))
        centroid = np.delete(straight, thumb, axis=0).mean(axis=0)
    else:  # where the moving pre-shaped fingers reach out
        centroid = tips[fingers].mean(axis=0)
    a = _unit(np.asarray(hand.approach_axis, dtype=float))
    f = centroid - a * (centroid @ a)
    if np.linalg.norm(f) < 1e-6:
        f = tips.mean(axis=0) - a * (tips.mean(axis=0) @ a)
    f = _unit(f)
    w = np.cross(a, f)
    others = [k for k in fingers if k != thumb] or [k for k in range(len(tips)) if k != thumb]
    squeeze = tips[others].mean(axis=0) - tips[thumb] if others else w
    return _HandShape(tips, loops, fingers, thumb, others, a, f, w, squeeze)


def _first(values: np.ndarray, best: float, tol: float = 1e-9) -> int:
    """Index of the first value within tol of best (equal extents: the lower axis wins)."""
    return int(np.flatnonzero(np.abs(values - best) <= tol)[0])


def rule_plan(hand, obj, grasp_type: str, preshape: dict | None = None,
              closed: dict | None = None) -> GraspPlan:
    """The rule's plan for a hand and an object at its resting pose (no simulator).

    The hand's shape comes from the numpy kinematics; the object's from its mesh at rest
    (``graspsim.scene.geometry``: centroid, horizontal axes of its footprint, extents), so the
    plan does not depend on where the object's file put its origin or which way it yawed it.
    """
    if grasp_type not in APPROACH:
        raise UnknownNameError("grasp type", grasp_type, GRASP_TYPES)
    d_pre, d_closed = default_postures(hand, grasp_type)
    preshape = d_pre if preshape is None else dict(preshape)
    closed = d_closed if closed is None else dict(closed)
    rule = approach_rule(hand, grasp_type)
    h = _hand_shape(hand, preshape, closed)
    a, f, w, tips, thumb, others = h.approach, h.reach, h.spread, h.tips, h.thumb, h.others

    # the object at rest, in coordinates along its own axes (z stays the world's)
    geo = rest_geometry(obj)
    lo, hi = geo.lo, geo.hi
    ext = hi - lo
    centre = (lo + hi) / 2.0
    com = geo.local(geo.centroid)
    long_axis = np.eye(3)[_first(ext, ext.max())]
    thin_h = np.eye(3)[_first(ext[:2], ext[:2].min())]
    side = rule.side
    if side == "auto":
        side = "side" if ext[2] > 1.3 * max(ext[0], ext[1]) else "top"
    if side == "top":
        d = np.array([0.0, 0.0, -1.0])
    else:
        horiz = long_axis.copy()
        horiz[2] = 0.0
        if np.linalg.norm(horiz) < 1e-6:  # standing object: come from its first axis
            d = np.array([-1.0, 0.0, 0.0])
        else:
            d = -_unit(np.cross([0.0, 0.0, 1.0], horiz))
    if rule.orient == "spread_long":
        target_axis = long_axis if abs(long_axis @ d) < 0.9 else np.eye(3)[0]
        rot = _align(a, w, d, target_axis)
        if (rot @ (tips[thumb] - tips.mean(axis=0)))[2] < -1e-6:  # keep the thumb up
            rot = _align(a, -w, d, target_axis)
    elif rule.orient == "spread_thin":
        rot = _align(a, w, d, thin_h)
    elif rule.orient == "fingers_down":
        rot = _align(a, f, d, np.array([0.0, 0.0, -1.0]))
    elif rule.orient == "squeeze_thin":
        rot = _align(a, h.squeeze, d, thin_h)
    elif rule.orient == "palm_up":
        across = np.cross([0.0, 0.0, 1.0], long_axis)
        if np.linalg.norm(across) < 1e-6:
            across = np.array([-1.0, 0.0, 0.0])
        rot = _align(a, f, np.array([0.0, 0.0, 1.0]), -across)
    else:
        raise SimulationError(f"unknown orient rule {rule.orient!r}")
    if rule.flip:
        rot = Rotation.from_rotvec(np.pi * d).as_matrix() @ rot
    if rule.tilt:
        rot = Rotation.from_rotvec(rule.tilt * (rot @ w)).as_matrix() @ rot

    # com target: the centroid across the approach, the middle of the object along it (so the
    # palm keeps its distance from the face it comes at, whatever the centroid's depth)
    target = com + d * float((centre - com) @ d) if rule.target == "com" else centre.copy()
    if rule.target == "top":
        target[2] = hi[2] - min(rule.top_depth, ext[2] / 2.0)
    # where the target point sits in the palm frame: for tips reach, midway between the
    # thumb tip and the other pre-shaped tips; for palm reach, the centre of the loop the
    # wrapping (non-thumb) fingers make at the closed posture, scaled by along_fingers
    if rule.reach == "tips" and thumb in h.fingers and others:
        middle = 0.5 * (tips[thumb] + tips[others].mean(axis=0))
    else:
        middle = rule.along_fingers * 2.0 * h.loops[others].mean(axis=0)
    if rule.reach == "tips":
        depth = float(middle @ a) + rule.clearance
    else:  # com target: half the object's size along d from the face the hand comes at
        half = 0.5 * float(np.abs(ext) @ np.abs(d)) if rule.target == "com" else 0.0
        depth = half + rule.clearance
    in_palm = middle - a * float(middle @ a) + a * depth
    if rule.offset is not None:
        in_palm = np.asarray(rule.offset, dtype=float)
    palm = target - rot @ in_palm
    if rule.move == "down":
        d = np.array([0.0, 0.0, -1.0])
    elif rule.move == "fingers":
        d = _unit(rot @ f)
    axes = geo.axes  # back to the world
    quat = Rotation.from_matrix(axes @ rot).as_quat()
    return GraspPlan(preshape, closed, axes @ palm, quat, axes @ d, rule.standoff)
