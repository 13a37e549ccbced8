"""Read and validate hand.yaml into a HandSpec (every mistake → SpecError with file and field)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from graspsim.assets import list_names, resolve
from graspsim.errors import SpecError
from graspsim.hands.assemble import finalise_spec, parse_fingers
from graspsim.hands.external import spec_from_external_urdf
from graspsim.hands.spec import Coupling, HandSpec, JointSpec, LinkSpec
from graspsim.model.fields import FieldReader, read_yaml_mapping
from graspsim.model.geometry import GEOMETRY_TYPES, Geometry, combined_mass_properties
from graspsim.model.transforms import segment_pose

MARKER = "hand.yaml"


def _read_yaml(path: Path) -> dict:
    return read_yaml_mapping(path, "hand spec")


def _geometry(r: FieldReader, data, where: str, folder: Path) -> Geometry:
    if not isinstance(data, dict):
        raise r.fail(where, "expected a mapping with a 'type'")
    gtype = r.get(data, "type", where)
    if gtype not in GEOMETRY_TYPES:
        raise r.fail(f"{where}.type", f"unknown geometry {gtype!r} (known: {GEOMETRY_TYPES})")
    if gtype in ("capsule", "cylinder") and ("from" in data or "to" in data):
        start = r.vector(r.get(data, "from", where), f"{where}.from")
        end = r.vector(r.get(data, "to", where), f"{where}.to")
        centre, rpy, length = segment_pose(start, end)  # for a capsule: the two cap centres
        xyz = tuple(float(c) for c in centre)
    else:
        xyz, rpy = r.origin(data, where)
        length = None
    kw: dict = {"type": gtype, "xyz": xyz, "rpy": tuple(rpy)}
    if gtype == "box":
        kw["size"] = r.vector(r.get(data, "size", where), f"{where}.size")
        for i, s in enumerate(kw["size"]):
            r.number(s, f"{where}.size[{i}]", positive=True)
    if gtype in ("cylinder", "capsule", "sphere"):
        kw["radius"] = r.number(r.get(data, "radius", where), f"{where}.radius", positive=True)
    if gtype in ("cylinder", "capsule"):
        if length is None:
            length = r.number(r.get(data, "length", where), f"{where}.length", positive=True)
        elif length <= 0:
            raise r.fail(f"{where}.to", "'from' and 'to' coincide")
        kw["length"] = length
    if gtype == "mesh":
        filename = r.name(r.get(data, "filename", where), f"{where}.filename")
        path = (folder / filename).resolve()
        if not path.is_relative_to(folder.resolve()):
            raise r.fail(f"{where}.filename", f"{filename!r} leaves the hand's folder (keep "
                         "meshes inside it)")
        if not path.is_file():
            raise r.fail(f"{where}.filename", f"mesh file not found: {path}")
        kw.update(filename=filename, mesh_path=path)
        scale = data.get("scale", 1.0)
        if isinstance(scale, (int, float)):
            scale = [scale] * 3
        kw["scale"] = r.vector(scale, f"{where}.scale")
    return Geometry(**kw)


def _link(r: FieldReader, data, where: str, folder: Path, default_color) -> LinkSpec:
    if not isinstance(data, dict):
        raise r.fail(where, "expected a mapping")
    name = r.name(r.get(data, "name", where), f"{where}.name")
    coll = r.get(data, "collision", where, []) or []
    vis = r.get(data, "visual", where, None)
    if not isinstance(coll, list):
        raise r.fail(f"{where}.collision", "expected a list of shapes")
    collisions = tuple(
        _geometry(r, g, f"{where}.collision[{i}]", folder) for i, g in enumerate(coll)
    )
    if vis is None:
        visuals = collisions
    elif not isinstance(vis, list):
        raise r.fail(f"{where}.visual", "expected a list of shapes")
    else:
        visuals = tuple(_geometry(r, g, f"{where}.visual[{i}]", folder) for i, g in enumerate(vis))
    mass = data.get("mass")
    density = data.get("density")
    if mass is None and density is None:
        raise r.fail(f"{where}.mass", "missing required field (give mass or density)")
    if mass is not None:
        mass = r.number(mass, f"{where}.mass", positive=True)
    else:
        density = r.number(density, f"{where}.density", positive=True)
    shapes = collisions or visuals
    if not shapes:
        raise r.fail(f"{where}.collision", "a link needs at least one shape for its inertia")
    m, com, inertia = combined_mass_properties(shapes, mass, density)
    color = data.get("color", default_color)
    color = r.vector(color, f"{where}.color", 4) if color is not None else (0.7, 0.7, 0.7, 1.0)
    return LinkSpec(name, collisions, visuals, m, tuple(float(c) for c in com), inertia, color)


def _joint(r: FieldReader, data, where: str, parent_default: str, folder: Path, color):
    if not isinstance(data, dict):
        raise r.fail(where, "expected a mapping")
    name = r.name(r.get(data, "name", where), f"{where}.name")
    parent = r.name(data.get("parent", parent_default), f"{where}.parent")
    xyz, rpy = r.origin(data, where)
    axis = np.array(r.vector(r.get(data, "axis", where), f"{where}.axis"))
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        raise r.fail(f"{where}.axis", "axis must be non-zero")
    axis = tuple(float(a) for a in axis / norm)
    limits = r.get(data, "limits", where)
    if not isinstance(limits, (list, tuple)) or len(limits) != 2:
        raise r.fail(f"{where}.limits", f"expected [lower, upper], got {limits!r}")
    lo, hi = (r.angle(v, f"{where}.limits[{i}]") for i, v in enumerate(limits))
    if lo > hi:
        raise r.fail(f"{where}.limits", f"lower {limits[0]} > upper {limits[1]}")
    effort = r.number(r.get(data, "effort", where), f"{where}.effort", positive=True)
    velocity = r.number(r.get(data, "velocity", where), f"{where}.velocity", positive=True)
    link = _link(r, r.get(data, "link", where), f"{where}.link", folder, color)
    joint = JointSpec(name, parent, link.name, xyz, rpy, axis, lo, hi, effort, velocity)
    coupling = None
    if "follows" in data:
        follows = r.name(data["follows"], f"{where}.follows")
        ratio = r.number(data.get("ratio", 1.0), f"{where}.ratio")
        offset = r.angle(data.get("offset", 0.0), f"{where}.offset")
        coupling = Coupling(follows, ratio, offset)
    return joint, link, coupling


def _dfs_order(r: FieldReader, palm: str, joints: list[JointSpec], wheres: list[str]):
    children: dict[str, list[int]] = {}
    child_of: dict[str, int] = {}
    for i, j in enumerate(joints):
        if j.child in child_of or j.child == palm:
            raise r.fail(f"{wheres[i]}.link.name", f"duplicate link name {j.child!r}")
        child_of[j.child] = i
    for i, j in enumerate(joints):
        if j.parent != palm and j.parent not in child_of:
            known = [palm, *child_of]
            raise r.fail(f"{wheres[i]}.parent",
                         f"unknown parent link {j.parent!r} (known: {known})")
        children.setdefault(j.parent, []).append(i)
    order: list[int] = []

    def visit(link: str) -> None:
        for i in children.get(link, []):
            order.append(i)
            visit(joints[i].child)

    visit(palm)
    if len(order) != len(joints):  # pragma: no cover - parents are checked above
        raise r.fail("joints", "the joints do not form a tree rooted at the palm")
    return order


#: Top-level keys of a hand.yaml (generated hands and external-URDF hands).
HAND_KEYS = frozenset({
    "name", "description", "assumptions", "units", "color", "palm", "joints", "fingers",
    "poses", "grasps", "mapping", "human", "palm_frame", "approach_axis", "synergies",
    "urdf", "palm_link", "couplings",
})


def parse_spec(path: Path, data: dict | None = None) -> HandSpec:
    """Validate a hand.yaml (already read or not) into a HandSpec; no files are written."""
    path = Path(path).resolve()
    data = _read_yaml(path) if data is None else data
    folder = path.parent
    units = data.get("units", "rad")
    if units not in ("rad", "deg"):
        raise SpecError(path, "units", f"expected 'rad' or 'deg', got {units!r}")
    r = FieldReader(path, math.pi / 180.0 if units == "deg" else 1.0)
    unknown = sorted(set(data) - HAND_KEYS)
    if unknown:
        raise r.fail(unknown[0], f"unknown top-level key (known: {', '.join(sorted(HAND_KEYS))})")
    name = r.name(data.get("name", folder.name), "name")
    if "urdf" in data:
        return spec_from_external_urdf(r, data, name, path)
    palm_data = r.get(data, "palm", "")
    palm_data = {"name": r.get(palm_data, "link", "palm"), **palm_data}
    default_color = data.get("color")
    palm = _link(r, palm_data, "palm", folder, default_color)
    joints, links, wheres, couplings = [], {palm.name: palm}, [], {}
    chains: dict[str, list[str]] = {}
    extra = r.get(data, "joints", "", []) or []
    if not isinstance(extra, list):
        raise r.fail("joints", "expected a list of joints")
    groups = [(None, "joints", extra)]
    fingers_data = r.get(data, "fingers", "")
    if not isinstance(fingers_data, list) or not fingers_data:
        raise r.fail("fingers", "expected a non-empty list of fingers")
    for fi, fd in enumerate(fingers_data):
        fname = r.name(r.get(fd, "name", f"fingers[{fi}]"), f"fingers[{fi}].name")
        fj = r.get(fd, "joints", f"fingers[{fi}]")
        if not isinstance(fj, list) or not fj:
            raise r.fail(f"fingers[{fi}].joints", "expected a non-empty list of joints")
        groups.append((fname, f"fingers[{fi}].joints", fj))
    seen_joints = set()
    for fname, gwhere, items in groups:
        prev = palm.name
        for ji, jd in enumerate(items):
            where = f"{gwhere}[{ji}]"
            joint, link, coupling = _joint(r, jd, where, prev, folder, default_color)
            if joint.name in seen_joints:
                raise r.fail(f"{where}.name", f"duplicate joint name {joint.name!r}")
            seen_joints.add(joint.name)
            joints.append(joint)
            wheres.append(where)
            links[link.name] = link
            if coupling:
                couplings[joint.name] = coupling
            if fname:
                chains.setdefault(fname, []).append(joint.name)
            prev = link.name
    for i, j in enumerate(joints):
        if j.name in couplings and couplings[j.name].follows not in seen_joints:
            leader = couplings[j.name].follows
            raise r.fail(f"{wheres[i]}.follows", f"unknown coupled joint {leader!r}")
    order = _dfs_order(r, palm.name, joints, wheres)
    joints = [joints[i] for i in order]
    fingers = parse_fingers(r, fingers_data, set(links), chains)
    urdf_path = folder / "hand.urdf"
    return finalise_spec(r, data, name, path, palm.name, joints, couplings, fingers, links,
                     urdf_path, True)


def list_hands() -> list[str]:
    """Names of the hands shipped in models/."""
    return list_names("models", MARKER)


def load_hand(name_or_path: str | os.PathLike, write_urdf: bool = True) -> HandSpec:
    """Load and validate a hand by name (models/) or path (folder or hand.yaml).

    A generated hand whose hand.urdf is missing or stale is (re)written next to hand.yaml.
    """
    path = resolve("models", name_or_path, MARKER)
    spec = parse_spec(path)
    if spec.generated and write_urdf:
        from graspsim.hands.urdf import write_urdf

        text = write_urdf(spec)
        current = spec.urdf_path.read_text() if spec.urdf_path.is_file() else None
        if current != text:
            try:
                spec.urdf_path.write_text(text)
            except OSError as exc:
                raise SpecError(spec.urdf_path, None,
                                f"stale URDF and cannot rewrite it ({exc.strerror}); "
                                "run `graspsim hands build`") from None
    return spec
