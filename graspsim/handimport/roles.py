"""Joint roles, the thumb, finger names, the approach axis and the palm frame of an imported hand.

All from the forward kinematics at the zero posture (every joint at 0, clipped into its limits),
in the root link's frame:

- a joint's *lever* runs from it to its finger's tip; its *closing direction* is the tip's
  velocity for a unit rotation toward the larger side of its range (``axis x lever``);
- *flexion*: the axis parallel (within 30 deg) to the axis of the finger's last joint and
  across the lever; *abduction*: across both the flexion axis and the lever; *roll*: the
  axis along the lever: it turns the finger about itself;
- the thumb's *opposed* roll and abduction values: those at which its flexion closes most
  straight toward the other fingertips when they make a loose fist;
- the *thumb*: a finger named so (``thumb``, or a name token ``th``), else the finger whose
  flexion closes most against the others' (it opposes them), else the one whose base is
  farthest from the others';
- the *approach axis*: the mean closing direction of the other fingers' flexion joints, made
  normal to their mean pointing direction — the side the fingers close towards;
- the *palm frame*: x the approach axis, z the fingers' mean pointing direction, y = z x x; its
  origin on the palm's collision surface along x, centred on the palm shapes along y and z.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np

from graspsim.handimport.tree import HandTree, draft_spec
from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.spec import HandSpec
from graspsim.model.transforms import matrix_to_rpy

#: cos of the largest angle between two flexion axes of one finger
PARALLEL = np.cos(np.radians(30.0))
#: |cos| above which an axis counts as along the finger
ALONG = 0.5
#: a finger opposes the others when its closing direction's cosine to theirs is below this
OPPOSES = 0.3
NON_THUMB_NAMES = ("index", "middle", "ring", "little", "pinky", "sixth", "seventh")


@dataclass(frozen=True)
class JointRole:
    """A finger joint's role, its closing sign (+1: positive angles close) and how it was found."""

    joint: str
    finger: str
    role: str  # flexion, abduction or roll
    sign: float
    how: str


@dataclass(frozen=True)
class HandFrame:
    """What the roles step infers: finger order and names, thumb, roles, approach, palm frame."""

    spec: HandSpec  # the draft spec with finger names, palm frame and approach axis
    roles: dict[str, JointRole]  # by joint (movable finger joints)
    thumb: str | None
    thumb_how: str
    approach_how: str
    palm_how: str
    opposition: dict[str, float]  # thumb roll/abduction joints: their opposed value (rad)
    notes: tuple[str, ...]  # what could not be inferred


def _zero(spec: HandSpec) -> np.ndarray:
    return spec.expand(np.zeros(len(spec.independent_joints)))


def _joint_frames(spec: HandSpec, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per movable joint: (position, unit axis) in the root frame at posture q."""
    poses = HandKinematics(spec).link_poses(q)
    out = {}
    for j in spec.joints:
        pose = poses[j.child]
        out[j.name] = (pose[:3, 3].copy(), pose[:3, :3] @ np.asarray(j.axis, dtype=float))
    return out


def _closing_sign(spec: HandSpec, name: str) -> float:
    j = spec.joint(name)
    return 1.0 if j.upper >= -j.lower else -1.0


def _tips(spec: HandSpec, q: np.ndarray) -> np.ndarray:
    return HandKinematics(spec).fingertip_positions(q)


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-12 else v


def classify_joints(spec: HandSpec, q: np.ndarray | None = None) -> dict[str, JointRole]:
    """Flexion, abduction or roll of every finger joint (see the module docstring)."""
    q = _zero(spec) if q is None else q
    frames, tips = _joint_frames(spec, q), _tips(spec, q)
    roles = {}
    for k, finger in enumerate(spec.fingers):
        joints = list(finger.joints)
        flex_axis = frames[joints[-1]][1]
        for name in joints:
            pos, axis = frames[name]
            along = _unit(tips[k] - pos)  # the lever from this joint to the tip
            if abs(axis @ flex_axis) >= PARALLEL and abs(axis @ along) < ALONG:
                role, how = "flexion", "axis parallel to the last joint's, across the finger"
            elif abs(axis @ along) < ALONG:
                role, how = "abduction", "axis across the flexion axis and the finger"
            else:
                role, how = "roll", f"axis along the finger (cos {abs(axis @ along):.2f})"
            if name == joints[-1]:
                how = "the finger's last joint"
            roles[name] = JointRole(name, finger.name, role, _closing_sign(spec, name), how)
    return roles


def closing_directions(spec: HandSpec, roles: dict[str, JointRole], q: np.ndarray
                       ) -> np.ndarray:
    """Per finger, the unit mean closing direction of its flexion joints' tip velocities."""
    frames, tips = _joint_frames(spec, q), _tips(spec, q)
    out = []
    for k, finger in enumerate(spec.fingers):
        total = np.zeros(3)
        for name in finger.joints:
            r = roles[name]
            if r.role == "flexion":
                pos, axis = frames[name]
                total += r.sign * np.cross(axis, tips[k] - pos)
        out.append(_unit(total))
    return np.array(out)


def _named_thumb(tree: HandTree) -> int | None:
    for pos, f in enumerate(tree.fingers):
        words = [f.leaf, f.tip_link, *f.joints]
        for w in words:
            low = w.lower()
            tokens = re.split(r"[^a-z0-9]+", low)
            if "thumb" in low or "th" in tokens:
                return pos
    return None


def _half_closed(spec: HandSpec, roles: dict, thumb: int) -> dict[str, float]:
    """The other fingers' flexion joints half-way to their closing limits (a loose fist)."""
    out = {}
    for k, finger in enumerate(spec.fingers):
        if k == thumb:
            continue
        for name in finger.joints:
            if roles[name].role == "flexion" and name not in spec.couplings:
                j = spec.joint(name)
                open_ = min(max(0.0, j.lower), j.upper)
                end = j.upper if roles[name].sign > 0 else j.lower
                out[name] = open_ + 0.5 * (end - open_)
    return out


def _opposition(spec: HandSpec, roles: dict, thumb: int) -> dict[str, float]:
    """Values of the thumb's roll and abduction joints at which its flexion closes most
    straight toward the other fingertips of a loose fist, from 9 samples of each joint's
    range, base joint first."""
    chosen: dict[str, float] = {}
    fist = _half_closed(spec, roles, thumb)
    for name in spec.fingers[thumb].joints:
        if roles[name].role == "flexion" or name in spec.couplings:
            continue
        j = spec.joint(name)
        best, value = None, 0.0
        for v in np.linspace(j.lower, j.upper, 9):
            q = spec.expand({**fist, **chosen, name: float(v)})
            tips = _tips(spec, q)
            target = _unit(np.delete(tips, thumb, axis=0).mean(axis=0) - tips[thumb])
            score = float(closing_directions(spec, roles, q)[thumb] @ target)
            if best is None or score > best + 1e-6:
                best, value = score, float(v)
        chosen[name] = value
    return chosen


def infer_frame(tree: HandTree, name: str = "imported") -> HandFrame:
    """Roles, thumb, finger names, approach axis and palm frame of a hand tree."""
    notes: list[str] = []
    spec = draft_spec(tree, name=name)
    q0 = _zero(spec)
    roles = classify_joints(spec, q0)
    closing = closing_directions(spec, roles, q0)
    tips = _tips(spec, q0)
    frames = _joint_frames(spec, q0)
    bases = np.array([frames[f.joints[0]][0] for f in spec.fingers])
    n = len(spec.fingers)
    thumb = _named_thumb(tree)
    thumb_how = "named so in the URDF"
    if thumb is None and n >= 2:
        agree = [float(closing[k] @ _unit(np.delete(closing, k, axis=0).mean(axis=0)))
                 for k in range(n)]
        k = int(np.argmin(agree))
        if agree[k] < OPPOSES:
            thumb = k
            thumb_how = f"its flexion closes against the other fingers' (cosine {agree[k]:.2f})"
        else:
            spread = [float(np.linalg.norm(bases[k] - np.delete(bases, k, axis=0).mean(axis=0)))
                      for k in range(n)]
            thumb = int(np.argmax(spread))
            thumb_how = (f"no finger opposes the others at the zero posture: the finger whose "
                         f"base is farthest from the others' ({spread[thumb] * 1000:.0f} mm)")
    if n < 2:
        thumb, thumb_how = None, "a single finger: no thumb"
        notes.append("thumb: a single finger, no thumb to oppose it")
    others = [k for k in range(n) if k != thumb] or list(range(n))
    mean_dir = _unit(np.mean([_unit(tips[k] - bases[k]) for k in others], axis=0))
    approach = np.mean(closing[others], axis=0)
    approach = _unit(approach - mean_dir * (approach @ mean_dir))
    if np.linalg.norm(approach) < 1e-6:
        approach = _unit(np.cross(mean_dir, [0.0, 1.0, 0.0]))
        notes.append("approach_axis: the fingers' flexion gives no closing side; a guess")
    x = approach
    z = _unit(mean_dir - x * (mean_dir @ x))
    y = np.cross(z, x)
    rot = np.column_stack([x, y, z])
    palm_points = _palm_vertices(tree)
    if len(palm_points):
        height = float((palm_points @ x).max())
        mid_y = 0.5 * float((palm_points @ y).max() + (palm_points @ y).min())
        mid_z = 0.5 * float((palm_points @ z).max() + (palm_points @ z).min())
        palm_how = ("on the palm's collision surface along the approach axis, centred on the "
                    "palm shapes; axes: x approach, z the fingers' pointing direction")
    else:
        height = float((bases @ x).mean())
        mid_y = float((bases @ y).mean())
        mid_z = float((bases @ z).min()) - 0.03
        palm_how = "the palm has no collision shape: 30 mm below the finger bases (a guess)"
        notes.append("palm_frame: the palm link has no collision shape; origin guessed")
    origin = height * x + mid_y * y + mid_z * z
    # finger order: thumb first, then the others by their base across the palm from the thumb
    if thumb is not None:
        side = {k: float(bases[k] @ y) for k in range(n)}
        rest = sorted(others, key=lambda k: (round(abs(side[k] - side[thumb]), 3), -side[k]))
        order = [thumb, *rest]
        names = ["thumb", *_other_names(len(rest))]
    else:
        order = sorted(range(n), key=lambda k: float(bases[k] @ y))
        names = _other_names(n)
    approach_how = ("the mean closing direction of the flexion joints of "
                    + ", ".join(names[order.index(k)] for k in others)
                    + " at the zero posture, made normal to their mean pointing direction")
    palm_frame = (tuple(float(round(v, 6)) for v in origin),
                  tuple(float(round(v, 9)) for v in matrix_to_rpy(rot)))
    approach_palm = (1.0, 0.0, 0.0)
    spec = draft_spec(tree, names, order, palm_frame, approach_palm, name)
    roles = {k: replace(r, finger=names[order.index(_finger_of(tree, k))])
             for k, r in roles.items()}
    opposition = _opposition(spec, roles, 0) if thumb is not None else {}  # thumb first now
    return HandFrame(spec, roles, "thumb" if thumb is not None else None, thumb_how,
                     approach_how, palm_how, opposition, tuple(notes))


def _finger_of(tree: HandTree, joint: str) -> int:
    for k, f in enumerate(tree.fingers):
        if joint in f.joints:
            return k
    raise KeyError(joint)


def _other_names(n: int) -> list[str]:
    names = list(NON_THUMB_NAMES[:n])
    return names + [f"finger{k + 1}" for k in range(len(names), n)]


def _palm_vertices(tree: HandTree) -> np.ndarray:
    """Collision vertices of the root and the links fixed to it, in the root frame."""
    from graspsim.model.transforms import transform

    poses = {tree.root: np.eye(4)}
    for j in tree.joints:
        if j.type == "fixed" and j.parent in poses:
            poses[j.child] = poses[j.parent] @ transform(j.origin_xyz, j.origin_rpy)
    points = []
    for link, pose in poses.items():
        for s in tree.model.links[link].collisions:
            v = s.geometry.mesh().vertices
            points.append(v @ pose[:3, :3].T + pose[:3, 3])
    return np.concatenate(points) if points else np.zeros((0, 3))
