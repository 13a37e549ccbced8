"""Fingers of an imported URDF: chains from the palm (the root) to the leaf links, and tips.

A finger is a path from the root to a leaf link with at least one movable joint on it; joints
on the paths of several leaves (a palm joint carrying two fingers) belong to no finger. Leaves
sharing their last movable joint (a tip link beside a sensor frame) are one finger. The tip
link is the deepest link after the finger's last movable joint with a collision shape; the tip
point is that link's collision point farthest along the chain (the mean of the mesh vertices
within ``TIP_TOLERANCE`` of the farthest), the chain's direction there being from the link's
origin to its shapes' centre (or the incoming joint's offset, for a shape centred on it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from graspsim.errors import SpecError
from graspsim.hands.spec import Coupling, FingerSpec, HandSpec, JointSpec
from graspsim.model.transforms import rpy_to_matrix
from graspsim.model.urdf import UrdfModel

#: m: vertices this close to the farthest one make up the tip point
TIP_TOLERANCE = 0.0005


@dataclass(frozen=True)
class TreeFinger:
    """A finger found in the tree: its own movable joints (base to tip), leaf and tip."""

    leaf: str
    joints: tuple[str, ...]
    tip_link: str
    tip_point: tuple[float, float, float]
    tip_how: str


@dataclass(frozen=True)
class HandTree:
    """The kinematic tree of an imported hand: root, joints, couplings and fingers."""

    model: UrdfModel
    root: str
    joints: tuple[JointSpec, ...]  # depth-first, fixed ones too
    couplings: dict[str, Coupling]
    fingers: tuple[TreeFinger, ...]
    palm_joints: tuple[str, ...]  # movable joints shared by several fingers
    ignored_leaves: tuple[str, ...]  # leaves with no movable joint on their path


def _joint_specs(model: UrdfModel) -> tuple[tuple[JointSpec, ...], dict[str, Coupling]]:
    joints, couplings = [], {}
    names = {j.name for j in model.joints}
    for j in model.joints:
        jtype = "fixed" if j.type == "fixed" else "revolute"
        joints.append(JointSpec(j.name, j.parent, j.child, j.xyz, j.rpy, j.axis, j.lower,
                                j.upper, j.effort, j.velocity, jtype))
        if j.mimic is not None:
            if j.mimic[0] not in names:
                raise SpecError(model.path, f"joint {j.name}.mimic",
                                f"mimics unknown joint {j.mimic[0]!r}")
            couplings[j.name] = Coupling(*j.mimic)
    movable = {j.name for j in joints if j.type != "fixed"}
    for follower, c in couplings.items():
        if c.follows not in movable:
            raise SpecError(model.path, f"joint {follower}.mimic",
                            f"mimics {c.follows!r}, which does not move")
        if c.follows in couplings:  # pragma: no cover - flatten_mimics ran first
            raise SpecError(model.path, f"joint {follower}.mimic",
                            f"mimics {c.follows!r}, itself a mimic joint (give the leader)")
    return tuple(joints), couplings


def flatten_mimics(model: UrdfModel) -> UrdfModel:
    """The model with every mimic chain (a mimics b, b mimics c) resolved to its leader
    (a = r_a (r_b c + o_b) + o_a): graspsim couples a joint to an independent one only.
    SpecError naming the joint for a mimic of an unknown joint or a mimic cycle."""
    by_name = {j.name: j for j in model.joints}
    out = []
    for j in model.joints:
        if j.mimic is None:
            out.append(j)
            continue
        leader, ratio, offset = j.mimic
        seen = [j.name]
        while leader in by_name and by_name[leader].mimic is not None:
            if leader in seen:
                raise SpecError(model.path, f"joint {j.name}.mimic",
                                f"mimic joints form a cycle: {' -> '.join([*seen, leader])}")
            seen.append(leader)
            up, r2, o2 = by_name[leader].mimic
            leader, ratio, offset = up, ratio * r2, ratio * o2 + offset
        if leader not in by_name:
            raise SpecError(model.path, f"joint {j.name}.mimic",
                            f"mimics unknown joint {leader!r}")
        out.append(replace(j, mimic=(leader, ratio, offset)))
    return replace(model, joints=tuple(out))


def _direction(model: UrdfModel, link: str, parent_joint: JointSpec | None) -> np.ndarray:
    """Chain direction at ``link``, in its frame: origin → shapes' centre, else incoming offset."""
    shapes = model.links[link].collisions
    if shapes:
        centre = np.mean([s.geometry.mesh().vertices.mean(axis=0) for s in shapes], axis=0)
        if np.linalg.norm(centre) > 1e-3:
            return centre / np.linalg.norm(centre)
    if parent_joint is not None:
        offset = rpy_to_matrix(parent_joint.origin_rpy).T @ np.asarray(parent_joint.origin_xyz)
        if np.linalg.norm(offset) > 1e-6:
            return offset / np.linalg.norm(offset)
    return np.array([0.0, 0.0, 1.0])


def tip_point(model: UrdfModel, link: str, parent_joint: JointSpec | None
              ) -> tuple[tuple[float, float, float], str]:
    """The farthest collision point of ``link`` along the chain, and how it was found."""
    shapes = model.links[link].collisions
    direction = _direction(model, link, parent_joint)
    if not shapes:
        return (0.0, 0.0, 0.0), f"link {link} has no collision shape: its origin"
    vertices = np.concatenate([s.geometry.mesh().vertices for s in shapes])
    along = vertices @ direction
    far = vertices[along >= along.max() - TIP_TOLERANCE].mean(axis=0)
    d = ", ".join(f"{v:.2f}" for v in direction)
    return (tuple(float(round(v, 6)) for v in far),
            f"farthest collision point of {link} along the chain direction ({d})")


def read_tree(model: UrdfModel) -> HandTree:
    """Fingers, tips, couplings and palm joints of a checked URDF model."""
    root = model.root
    joints, couplings = _joint_specs(model)
    parent = {j.child: j for j in joints}
    has_children = {j.parent for j in joints}
    leaves = [n for n in model.links if n not in has_children and n != root]
    paths: dict[str, list[JointSpec]] = {}
    for leaf in leaves:
        chain, link = [], leaf
        while link in parent:
            chain.append(parent[link])
            link = parent[link].parent
        paths[leaf] = list(reversed(chain))
    use = {}
    for j in joints:
        if j.type == "fixed":
            continue
        use[j.name] = sum(any(p.name == j.name for p in path) for path in paths.values())
    by_last: dict[str, list[str]] = {}
    ignored = []
    for leaf in leaves:
        movable = [j for j in paths[leaf] if j.type != "fixed"]
        if not movable:
            ignored.append(leaf)
            continue
        by_last.setdefault(movable[-1].name, []).append(leaf)
    # leaves sharing their last movable joint form one finger (counted once)
    for group in by_last.values():
        for leaf in group[1:]:
            for j in paths[leaf]:
                if j.type != "fixed" and j.name in use:
                    use[j.name] -= 1
    fingers = []
    for last, group in by_last.items():
        best = None
        for leaf in group:
            path = paths[leaf]
            k = max(i for i, j in enumerate(path) if j.name == last)
            tip, tip_joint = path[k].child, path[k]
            for j in path[k + 1:]:  # deepest link after the last movable joint with a shape
                if model.links[j.child].collisions:
                    tip, tip_joint = j.child, j
            point, how = tip_point(model, tip, tip_joint)
            reach = float(np.linalg.norm(point))
            if best is None or reach > best[0]:
                own = tuple(j.name for j in path if j.type != "fixed" and use[j.name] == 1)
                best = (reach, TreeFinger(leaf, own, tip, point, how))
        if best[1].joints:
            fingers.append(best[1])
    if not fingers:
        raise SpecError(model.path, "joint",
                        "no fingers found: no leaf link has a movable joint of its own on its "
                        "path from the root")
    palm_joints = tuple(n for n, k in use.items() if k > 1)
    return HandTree(model, root, joints, couplings, tuple(fingers), palm_joints, tuple(ignored))


def draft_spec(tree: HandTree, names: list[str] | None = None, order: list[int] | None = None,
               palm_frame=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), approach=(1.0, 0.0, 0.0),
               name: str = "imported") -> HandSpec:
    """A HandSpec of the tree (no postures yet) for kinematics while inferring the rest."""
    order = list(range(len(tree.fingers))) if order is None else order
    names = names or [tree.fingers[k].leaf for k in order]
    fingers = tuple(FingerSpec(n, tree.fingers[k].joints, tree.fingers[k].tip_link,
                               tree.fingers[k].tip_point) for n, k in zip(names, order,
                                                                           strict=True))
    return HandSpec(name=name, source=tree.model.path, urdf_path=tree.model.path,
                    palm_link=tree.root, all_joints=tree.joints, couplings=dict(tree.couplings),
                    fingers=fingers, palm_frame=palm_frame, approach_axis=approach,
                    poses={"zero": {}}, grasps={}, mapping={}, generated=False)
