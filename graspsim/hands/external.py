"""Hands given as an existing URDF (``urdf: hand.urdf`` in hand.yaml), via model.urdf."""

from __future__ import annotations

from pathlib import Path

from graspsim.hands.assemble import finalise_spec, parse_fingers
from graspsim.hands.spec import Coupling, HandSpec, JointSpec
from graspsim.model.fields import FieldReader
from graspsim.model.urdf import UrdfModel, read_urdf


def _joints_of(model: UrdfModel) -> tuple[str, list[JointSpec], dict[str, Coupling]]:
    """Root link, joints in PyBullet's (depth-first) order and <mimic> couplings of a URDF."""
    joints, couplings = [], {}
    for j in model.joints:
        out_type = "fixed" if j.type == "fixed" else "revolute"
        joints.append(JointSpec(j.name, j.parent, j.child, j.xyz, j.rpy, j.axis, j.lower,
                                j.upper, j.effort, j.velocity, out_type))
        if j.mimic is not None:
            couplings[j.name] = Coupling(*j.mimic)
    return model.root, joints, couplings


def spec_from_external_urdf(r: FieldReader, data: dict, name: str, path: Path) -> HandSpec:
    """A HandSpec for a hand.yaml that points at an existing URDF (``urdf: hand.urdf``)."""
    urdf_path = (path.parent / r.name(data["urdf"], "urdf")).resolve()
    if not urdf_path.is_relative_to(path.parent.resolve()):
        raise r.fail("urdf", f"{data['urdf']!r} leaves the hand's folder (keep the URDF and "
                     "its meshes inside it)")
    if not urdf_path.is_file():
        raise r.fail("urdf", f"URDF file not found: {urdf_path}")
    root, joints, couplings = _joints_of(read_urdf(urdf_path))
    palm = r.name(r.get(data, "palm_link", ""), "palm_link")
    if palm != root:
        raise r.fail("palm_link", f"{palm!r} is not the URDF's root link {root!r}")
    extra = r.get(data, "couplings", "", {}) or {}
    if not isinstance(extra, dict):
        raise r.fail("couplings", "expected a mapping joint -> {follows, ratio, offset}")
    for follower, cd in extra.items():
        follows = r.name(r.get(cd, "follows", f"couplings.{follower}"),
                         f"couplings.{follower}.follows")
        couplings[follower] = Coupling(
            follows,
            r.number(cd.get("ratio", 1.0), f"couplings.{follower}.ratio"),
            r.angle(cd.get("offset", 0.0), f"couplings.{follower}.offset"),
        )
    fingers_data = r.get(data, "fingers", "")
    if not isinstance(fingers_data, list) or not fingers_data:
        raise r.fail("fingers", "expected a non-empty list of fingers")
    parent_joint = {j.child: j for j in joints}
    chains = {}
    for fi, fd in enumerate(fingers_data):
        tip = r.get(r.get(fd, "tip", f"fingers[{fi}]"), "link", f"fingers[{fi}].tip")
        chain, link = [], tip
        while link in parent_joint:
            j = parent_joint[link]
            if j.type != "fixed":
                chain.append(j.name)
            link = j.parent
        chains[fd.get("name")] = list(reversed(chain))
    links = {root, *parent_joint}
    fingers = parse_fingers(r, fingers_data, links, chains)
    return finalise_spec(r, data, name, path, palm, joints, couplings, fingers, None,
                         urdf_path, False)
