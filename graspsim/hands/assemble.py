"""The common tail of reading a hand.yaml: fingers, frames, postures, grasps, mapping, human."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspsim.hands.spec import APPROACH_FIELDS, FingerSpec, GraspPosture, HandSpec
from graspsim.hands.synergy import parse_synergies
from graspsim.model.fields import FieldReader
from graspsim.types import GRASP_TYPES

REQUIRED_POSES = ("zero", "open", "closed")


def _postures(r: FieldReader, data, where: str, independent: tuple[str, ...]) -> dict[str, float]:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise r.fail(where, "expected a mapping joint -> angle")
    out = {}
    for key, value in data.items():
        if key not in independent:
            raise r.fail(f"{where}.{key}", f"not an independent joint (known: {independent})")
        out[key] = r.angle(value, f"{where}.{key}")
    return out


def _approach(r: FieldReader, data, where: str) -> dict[str, object]:
    """The optional per-grasp approach overrides (see spec.APPROACH_FIELDS)."""
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise r.fail(where, "expected a mapping of approach settings")
    out: dict[str, object] = {}
    for key, value in data.items():
        kind = APPROACH_FIELDS.get(key)
        at = f"{where}.{key}"
        if kind is None:
            raise r.fail(at, f"unknown approach setting (known: {tuple(APPROACH_FIELDS)})")
        if isinstance(kind, tuple):
            if value not in kind:
                raise r.fail(at, f"expected one of {kind}, got {value!r}")
            out[key] = value
        elif kind is bool:
            if not isinstance(value, bool):
                raise r.fail(at, f"expected true or false, got {value!r}")
            out[key] = value
        elif kind is tuple:
            out[key] = r.vector(value, at)
        elif key == "tilt":
            out[key] = r.angle(value, at)
        else:
            out[key] = r.number(value, at)
    return out


def finalise_spec(r: FieldReader, data: dict, name: str, source: Path, palm: str, all_joints,
                  couplings, fingers, links, urdf_path: Path | None,
                  generated: bool) -> HandSpec:
    """Common tail: frames, postures, grasps, mapping, human parameters."""
    movable = [j.name for j in all_joints if j.type != "fixed"]
    names = set(movable)
    for follower, c in couplings.items():
        if follower not in names:
            raise r.fail(f"couplings.{follower}", f"unknown coupled joint {follower!r}")
        if c.follows not in names:
            raise r.fail(f"couplings.{follower}.follows", f"unknown joint {c.follows!r}")
        if c.follows in couplings:
            raise r.fail(f"couplings.{follower}.follows", f"{c.follows!r} is itself coupled")
    independent = tuple(n for n in movable if n not in couplings)
    pf = r.get(data, "palm_frame", "", {}) or {}
    pf_xyz, pf_rpy = r.origin({"origin": pf}, "palm_frame")
    approach = np.array(r.vector(r.get(data, "approach_axis", ""), "approach_axis"))
    if np.linalg.norm(approach) < 1e-9:
        raise r.fail("approach_axis", "must be non-zero")
    approach = tuple(float(a) for a in approach / np.linalg.norm(approach))
    poses_data = r.get(data, "poses", "", {}) or {}
    if not isinstance(poses_data, dict):
        raise r.fail("poses", "expected a mapping of named postures")
    poses = {k: _postures(r, v, f"poses.{k}", independent) for k, v in poses_data.items()}
    limits = {j.name: (j.lower, j.upper) for j in all_joints if j.type != "fixed"}
    for pose, values in poses.items():
        for joint, value in values.items():
            lo, hi = limits[joint]
            if not lo - 1e-9 <= value <= hi + 1e-9:
                s = r.angle_scale
                raise r.fail(f"poses.{pose}.{joint}", f"{value / s:g} is outside the joint's "
                             f"limits [{lo / s:g}, {hi / s:g}]")
    poses.setdefault("zero", {})
    for p in REQUIRED_POSES:
        if p not in poses:
            raise r.fail(f"poses.{p}", "missing required pose")
    grasps_data = r.get(data, "grasps", "")
    if not isinstance(grasps_data, dict):
        raise r.fail("grasps", "expected a mapping grasp type -> {preshape, closed}")
    grasps = {}
    for g in GRASP_TYPES:  # a hand may define only some types (a gripper has no hook grip)
        if g not in grasps_data:
            continue
        gd = r.get(grasps_data, g, "grasps")
        grasps[g] = GraspPosture(
            _postures(r, r.get(gd, "preshape", f"grasps.{g}"), f"grasps.{g}.preshape", independent),
            _postures(r, r.get(gd, "closed", f"grasps.{g}"), f"grasps.{g}.closed", independent),
            _approach(r, gd.get("approach"), f"grasps.{g}.approach"),
        )
    for g in grasps_data:
        if g not in GRASP_TYPES:
            raise r.fail(f"grasps.{g}", f"unknown grasp type (known: {GRASP_TYPES})")
    if not grasps:
        raise r.fail("grasps", f"define at least one grasp type of {', '.join(GRASP_TYPES)}")
    mapping = data.get("mapping") or {}
    if not isinstance(mapping, dict):
        raise r.fail("mapping", "expected a mapping (or {})")
    human = data.get("human")
    human_length = None
    if human is not None:
        human_length = r.number(r.get(human, "hand_length", "human"), "human.hand_length",
                                positive=True)
    return HandSpec(
        name=name, source=source, urdf_path=urdf_path, palm_link=palm,
        all_joints=tuple(all_joints), couplings=couplings, fingers=tuple(fingers),
        palm_frame=(pf_xyz, pf_rpy), approach_axis=approach, poses=poses, grasps=grasps,
        mapping=mapping, links=links, human_length=human_length, human_params=human,
        description=str(data.get("description", "")).strip(), generated=generated,
        synergies=parse_synergies(source, data.get("synergies"), independent),
    )


def parse_fingers(r: FieldReader, fingers_data: list, known_links: set[str],
                  chains: dict[str, list[str]]) -> list[FingerSpec]:
    """The fingers of a hand.yaml: name, joint chain, tip link and tip point."""
    fingers = []
    for fi, fd in enumerate(fingers_data):
        where = f"fingers[{fi}]"
        fname = r.name(r.get(fd, "name", where), f"{where}.name")
        tip = r.get(fd, "tip", where)
        tip_link = r.name(r.get(tip, "link", f"{where}.tip"), f"{where}.tip.link")
        if tip_link not in known_links:
            raise r.fail(f"{where}.tip.link", f"unknown link {tip_link!r}")
        point = r.vector(r.get(tip, "point", f"{where}.tip"), f"{where}.tip.point")
        fingers.append(FingerSpec(fname, tuple(chains.get(fname, ())), tip_link, point))
    return fingers


