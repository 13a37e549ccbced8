"""The one URDF writer and reader: deterministic XML pieces, and parsed joints, links, shapes.

Writing: :func:`origin_xml`, :func:`geometry_xml`, :func:`inertial_xml`, :func:`shape_xml`
and :func:`joint_xml` give fixed element order and float text (``digits`` significant
digits), so the same model always gives the same bytes. Reading: :func:`read_urdf` parses a
file once into :class:`UrdfJoint` and :class:`UrdfLink` records (with ``<mimic>``, inertials,
visual and collision shapes as :class:`~graspsim.model.geometry.Geometry`); every problem is
a SpecError naming the file and the element.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import SpecError
from graspsim.model.geometry import Geometry
from graspsim.model.text import fmt, vec
from graspsim.model.transforms import rpy_to_matrix

JOINT_TYPES = ("revolute", "continuous", "fixed")


# ------------------------------------------------------------------------------ writing
def origin_xml(xyz, rpy, digits: int = 10) -> str:
    """``<origin xyz=… rpy=…/>``."""
    return f'<origin xyz="{vec(xyz, digits)}" rpy="{vec(rpy, digits)}"/>'


def geometry_xml(g: Geometry, digits: int = 10) -> str:
    """The element inside ``<geometry>`` for one shape."""
    if g.type == "box":
        return f'<box size="{vec(g.size, digits)}"/>'
    if g.type == "sphere":
        return f'<sphere radius="{fmt(g.radius, digits)}"/>'
    if g.type in ("cylinder", "capsule"):
        return (f'<{g.type} radius="{fmt(g.radius, digits)}" '
                f'length="{fmt(g.length, digits)}"/>')
    return f'<mesh filename="{g.filename}" scale="{vec(g.scale, digits)}"/>'


def inertial_xml(mass: float, com, rpy, inertia: np.ndarray, digits: int = 10,
                 indent: str = "    ") -> list[str]:
    """``<inertial>`` lines: mass, CoM frame and the full inertia tensor in that frame."""
    i = np.asarray(inertia, dtype=float)
    f = lambda v: fmt(v, digits)  # noqa: E731
    return [
        f"{indent}<inertial>",
        f"{indent}  {origin_xml(com, rpy, digits)}",
        f'{indent}  <mass value="{f(mass)}"/>',
        f'{indent}  <inertia ixx="{f(i[0, 0])}" ixy="{f(i[0, 1])}" ixz="{f(i[0, 2])}" '
        f'iyy="{f(i[1, 1])}" iyz="{f(i[1, 2])}" izz="{f(i[2, 2])}"/>',
        f"{indent}</inertial>",
    ]


def shape_xml(tag: str, g: Geometry, material: str | None = None, rgba=None,
              digits: int = 10, indent: str = "    ") -> list[str]:
    """A ``<visual>`` or ``<collision>`` element (a visual may carry a named colour)."""
    lines = [f"{indent}<{tag}>", f"{indent}  {origin_xml(g.xyz, g.rpy, digits)}",
             f"{indent}  <geometry>{geometry_xml(g, digits)}</geometry>"]
    if material is not None:
        lines.append(f'{indent}  <material name="{material}"><color rgba="{vec(rgba, digits)}"/>'
                     "</material>")
    lines.append(f"{indent}</{tag}>")
    return lines


def joint_xml(name: str, jtype: str, parent: str, child: str, xyz, rpy, axis=None,
              limits: tuple[float, float, float, float] | None = None,
              mimic: tuple[str, float, float] | None = None, digits: int = 10) -> list[str]:
    """A ``<joint>`` element; ``limits`` = (lower, upper, effort, velocity), ``mimic`` =
    (leader joint, multiplier, offset)."""
    lines = [
        f'  <joint name="{name}" type="{jtype}">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f"    {origin_xml(xyz, rpy, digits)}",
    ]
    if jtype != "fixed":
        lower, upper, effort, velocity = limits
        lines += [
            f'    <axis xyz="{vec(axis, digits)}"/>',
            f'    <limit lower="{fmt(lower, digits)}" upper="{fmt(upper, digits)}" '
            f'effort="{fmt(effort, digits)}" velocity="{fmt(velocity, digits)}"/>',
            '    <dynamics damping="0" friction="0"/>',
        ]
    if mimic is not None:
        leader, multiplier, offset = mimic
        lines.append(f'    <mimic joint="{leader}" multiplier="{fmt(multiplier, digits)}" '
                     f'offset="{fmt(offset, digits)}"/>')
    lines.append("  </joint>")
    return lines


# ------------------------------------------------------------------------------ reading
@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>``: type, parent/child links, origin, axis, limits and ``<mimic>``."""

    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]  # unit vector
    lower: float
    upper: float
    effort: float
    velocity: float
    mimic: tuple[str, float, float] | None = None  # (leader, multiplier, offset)


@dataclass(frozen=True)
class UrdfShape:
    """A visual or collision shape with its colour (None when the URDF gives none)."""

    geometry: Geometry
    rgba: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class UrdfInertial:
    """Mass, centre of mass and the inertia tensor in the link frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class UrdfLink:
    """One ``<link>``: its inertial (if any) and its shapes."""

    name: str
    inertial: UrdfInertial | None
    visuals: tuple[UrdfShape, ...]
    collisions: tuple[UrdfShape, ...]


@dataclass(frozen=True)
class UrdfModel:
    """A parsed URDF: links in file order, joints depth-first from the root (PyBullet's order)."""

    path: Path
    name: str
    roots: tuple[str, ...]  # links that are no joint's child (a kinematic tree has one)
    links: dict[str, UrdfLink]
    joints: tuple[UrdfJoint, ...]

    @property
    def root(self) -> str:
        """The one root link; SpecError when the links do not form one tree."""
        if len(self.roots) != 1:
            raise SpecError(self.path, "link",
                            f"expected exactly one root link, found {list(self.roots)}")
        return self.roots[0]


def floats(source: Path, text: str | None, n: int, where: str) -> tuple[float, ...]:
    """Exactly ``n`` numbers from an attribute's text, or SpecError naming ``where``."""
    try:
        values = tuple(float(v) for v in (text or "").split())
    except ValueError:
        values = ()
    if len(values) != n:
        raise SpecError(source, where, f"expected {n} numbers, got {text!r}")
    return values


def _attr(source: Path, element, attr: str, n: int, default: str, where: str):
    text = element.get(attr, default) if element is not None else default
    return floats(source, text, n, where)


def _origin(source: Path, element, where: str):
    origin = element.find("origin")
    return (_attr(source, origin, "xyz", 3, "0 0 0", f"{where}.origin.xyz"),
            _attr(source, origin, "rpy", 3, "0 0 0", f"{where}.origin.rpy"))


def _geometry(source: Path, element, where: str, strict: bool) -> Geometry | None:
    shape = element.find("geometry")
    child = list(shape)[0] if shape is not None and len(shape) else None
    if child is None:
        if strict:
            raise SpecError(source, where, "no geometry")
        return None
    xyz, rpy = _origin(source, element, where)
    at = f"{where}.{child.tag}"
    if child.tag == "sphere":
        return Geometry("sphere", xyz, rpy,
                        radius=_attr(source, child, "radius", 1, "", f"{at}.radius")[0])
    if child.tag == "box":
        return Geometry("box", xyz, rpy, size=_attr(source, child, "size", 3, "", f"{at}.size"))
    if child.tag in ("cylinder", "capsule"):
        return Geometry(child.tag, xyz, rpy,
                        radius=_attr(source, child, "radius", 1, "", f"{at}.radius")[0],
                        length=_attr(source, child, "length", 1, "", f"{at}.length")[0])
    if child.tag == "mesh":
        filename = child.get("filename", "")
        path = source.parent / filename.removeprefix("package://")
        scale = _attr(source, child, "scale", 3, "1 1 1", f"{at}.scale")
        return Geometry("mesh", xyz, rpy, filename=filename, mesh_path=path, scale=scale)
    if strict:
        raise SpecError(source, where, f"unsupported geometry <{child.tag}>")
    return None


def _rgba(visual, named: dict) -> tuple[float, ...] | None:
    material = visual.find("material")
    if material is None:
        return None
    color = material.find("color")
    color = color if color is not None else named.get(material.get("name"))
    if color is None:
        return None
    return tuple(float(v) for v in color.get("rgba", "0.75 0.75 0.78 1").split())


def _inertial(source: Path, link, where: str) -> UrdfInertial | None:
    inertial = link.find("inertial")
    if inertial is None:
        return None
    if inertial.find("mass") is None or inertial.find("inertia") is None:
        raise SpecError(source, f"{where}.inertial", "needs <mass> and <inertia>")
    mass = _attr(source, inertial.find("mass"), "value", 1, "", f"{where}.inertial.mass")[0]
    xyz, rpy = _origin(source, inertial, f"{where}.inertial")
    el = inertial.find("inertia")
    v = {k: _attr(source, el, k, 1, "0", f"{where}.inertial.inertia.{k}")[0]
         for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    local = np.array([[v["ixx"], v["ixy"], v["ixz"]],
                      [v["ixy"], v["iyy"], v["iyz"]],
                      [v["ixz"], v["iyz"], v["izz"]]])
    rot = rpy_to_matrix(rpy)
    return UrdfInertial(mass, np.array(xyz), rot @ local @ rot.T)


def _joint(source: Path, e, where: str) -> UrdfJoint:
    name, jtype = e.get("name"), e.get("type")
    if jtype not in JOINT_TYPES:
        raise SpecError(source, where, f"unsupported joint type {jtype!r}")
    parent, child = e.find("parent"), e.find("child")
    if parent is None or child is None:
        raise SpecError(source, where, "missing parent or child")
    xyz, rpy = _origin(source, e, where)
    axis = np.array(_attr(source, e.find("axis"), "xyz", 3, "1 0 0", f"{where}.axis"))
    axis = tuple(float(a) for a in axis / max(np.linalg.norm(axis), 1e-12))
    limit = e.find("limit")
    attrs = dict(limit.attrib) if limit is not None else {}
    try:
        get = {k: float(attrs.get(k, d)) for k, d in
               (("lower", 0.0), ("upper", 0.0), ("effort", 1.0), ("velocity", 1.0))}
    except ValueError as exc:
        raise SpecError(source, f"{where}.limit", str(exc)) from None
    lower, upper = ((-math.pi, math.pi) if jtype == "continuous"
                    else (get["lower"], get["upper"]))
    if lower > upper:
        raise SpecError(source, f"{where}.limit", f"lower {lower} > upper {upper}")
    mimic = e.find("mimic")
    coupling = None
    if mimic is not None:
        coupling = (mimic.get("joint"), float(mimic.get("multiplier", 1.0)),
                    float(mimic.get("offset", 0.0)))
    return UrdfJoint(name, jtype, parent.get("link"), child.get("link"), xyz, rpy, axis,
                     lower, upper, get["effort"] or 1.0, get["velocity"] or 1.0, coupling)


def _depth_first(links: Sequence[str], joints: list[UrdfJoint]):
    """Root links and the joints depth-first from the root (file order without one root)."""
    child_links = {j.child for j in joints}
    roots = tuple(n for n in links if n not in child_links)
    if len(roots) != 1:
        return roots, tuple(joints)
    children: dict[str, list[UrdfJoint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    order: list[UrdfJoint] = []

    def visit(link: str) -> None:
        for j in children.get(link, []):
            order.append(j)
            visit(j.child)

    visit(roots[0])
    return roots, tuple(order)


def read_urdf(path: str | Path, strict_shapes: bool = True) -> UrdfModel:
    """Parse a URDF file; ``strict_shapes=False`` skips shapes it cannot read instead of failing."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise SpecError(path, None, f"cannot parse URDF: {exc}") from None
    named = {m.get("name"): m.find("color") for m in root.findall("material")}
    links: dict[str, UrdfLink] = {}
    for li, link in enumerate(root.findall("link")):
        where = f"link[{li}] {link.get('name')}"
        visuals, collisions = [], []
        for tag, out, strict in (("visual", visuals, False),
                                 ("collision", collisions, strict_shapes)):
            for si, element in enumerate(link.findall(tag)):
                g = _geometry(path, element, f"{tag}[{si}]", strict)
                if g is not None:
                    out.append(UrdfShape(g, _rgba(element, named) if tag == "visual" else None))
        links[link.get("name")] = UrdfLink(link.get("name"), _inertial(path, link, where),
                                           tuple(visuals), tuple(collisions))
    joints = [_joint(path, e, f"joint[{i}] {e.get('name')}")
              for i, e in enumerate(root.findall("joint"))]
    roots, ordered = _depth_first(list(links), joints)
    return UrdfModel(path, root.get("name", ""), roots, links, ordered)
