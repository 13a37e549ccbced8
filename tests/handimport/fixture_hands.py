"""Hand URDFs of other makes and shapes, written programmatically for `hands import` tests.

Three hands, none tuned on the import: ``claw3`` (3 fingers, no finger named thumb, fingers
along the root's +x with the palm facing -z, flexion closing toward negative angles, mimic
distal joints, box collisions, a dummy base link and tip frames without shapes), ``quad4`` (4
fingers, Allegro-like numbered links, a side thumb on a rotation joint, collision meshes under
``package://quad4/meshes``) and ``penta5`` (5 fingers, Shadow-like ``th``/``ff``/``mf``/``rf``/
``lf`` names, a thumb rotation joint, two mimic joints per finger, fingers along +y).

Run as a script to write all three: ``python tests/handimport/fixture_hands.py OUT``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from graspsim.model.transforms import matrix_to_rpy, rpy_to_matrix


@dataclass
class Segment:
    """One joint and the link it moves (a capsule or box along the link's z)."""

    joint: str
    link: str
    axis: tuple[float, float, float]
    limits: tuple[float, float]  # degrees
    length: float  # m, to the next joint (or the tip)
    radius: float = 0.009
    mimic: tuple[str, float] | None = None


@dataclass
class Finger:
    """A finger: base origin in the canonical palm frame and its segments."""

    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]  # degrees
    segments: list[Segment]
    tip_frame: str | None = None  # a shapeless link fixed at the tip


@dataclass
class HandDesign:
    """A hand in the canonical frame (x out of the palm, z along the fingers), turned by
    ``turn`` (rpy degrees) into its URDF's root frame."""

    name: str
    palm: str
    palm_size: tuple[float, float, float]
    fingers: list[Finger]
    turn: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shape: str = "capsule"  # capsule, box or mesh
    base_link: str | None = None  # a dummy root fixed to the palm
    extra: list[str] = field(default_factory=list)


def _f(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.atleast_1d(v))


def _inertial(mass: float, length: float, radius: float, centre) -> str:
    i_long = 0.5 * mass * radius ** 2
    i_side = mass * (3 * radius ** 2 + length ** 2) / 12.0
    return (f'<inertial><origin xyz="{_f(centre)}" rpy="0 0 0"/><mass value="{mass:.6g}"/>'
            f'<inertia ixx="{i_side:.6g}" ixy="0" ixz="0" iyy="{i_side:.6g}" iyz="0" '
            f'izz="{i_long:.6g}"/></inertial>')


def _segment_shape(design: HandDesign, seg: Segment, folder: Path) -> str:
    r, length = seg.radius, seg.length
    centre = (0.0, 0.0, length / 2.0)
    if design.shape == "box":
        geo = f'<box size="{_f([2 * r, 2 * r, length - 0.002])}"/>'
    elif design.shape == "mesh":
        mesh = trimesh.creation.capsule(height=max(length - 2 * r, 1e-3), radius=r,
                                        count=[12, 12])
        mesh.apply_translation(centre)
        (folder / "meshes").mkdir(parents=True, exist_ok=True)
        mesh.export(folder / "meshes" / f"{seg.link}.stl")
        return (f'<collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename='
                f'"package://{design.name}/meshes/{seg.link}.stl"/></geometry></collision>')
    else:
        geo = f'<capsule radius="{r:.6g}" length="{max(length - 2 * r, 1e-3):.6g}"/>'
    return (f'<collision><origin xyz="{_f(centre)}" rpy="0 0 0"/><geometry>{geo}</geometry>'
            f'</collision><visual><origin xyz="{_f(centre)}" rpy="0 0 0"/><geometry>{geo}'
            f'</geometry></visual>')


def design_urdf(design: HandDesign, folder: Path) -> str:
    """The URDF text of a design (mesh files, if any, written under ``folder/meshes``)."""
    turn = rpy_to_matrix(np.radians(design.turn))
    px, py, pz = design.palm_size
    palm_centre = turn @ np.array([-px / 2.0, 0.0, pz / 2.0])
    palm_rpy = matrix_to_rpy(turn)
    out = ['<?xml version="1.0"?>', f'<robot name="{design.name}">']
    if design.base_link:
        out.append(f'<link name="{design.base_link}"/>')
        out.append(f'<joint name="{design.base_link}_to_palm" type="fixed"><parent link='
                   f'"{design.base_link}"/><child link="{design.palm}"/><origin xyz="0 0 0" '
                   'rpy="0 0 0"/></joint>')
    box = f'<box size="{_f(design.palm_size)}"/>'
    out.append(f'<link name="{design.palm}">{_inertial(0.4, pz, px, palm_centre)}'
               f'<collision><origin xyz="{_f(palm_centre)}" rpy="{_f(palm_rpy)}"/><geometry>'
               f'{box}</geometry></collision><visual><origin xyz="{_f(palm_centre)}" '
               f'rpy="{_f(palm_rpy)}"/><geometry>{box}</geometry></visual></link>')
    for finger in design.fingers:
        parent = design.palm
        base = turn @ rpy_to_matrix(np.radians(finger.rpy))
        xyz, rpy = turn @ np.array(finger.xyz), matrix_to_rpy(base)
        for seg in finger.segments:
            mass = 0.02 + 0.4 * seg.length
            out.append(f'<link name="{seg.link}">'
                       f'{_inertial(mass, seg.length, seg.radius, (0, 0, seg.length / 2))}'
                       f'{_segment_shape(design, seg, folder)}</link>')
            lo, hi = np.radians(seg.limits)
            mimic = (f'<mimic joint="{seg.mimic[0]}" multiplier="{seg.mimic[1]:g}" '
                     'offset="0"/>' if seg.mimic else "")
            out.append(f'<joint name="{seg.joint}" type="revolute"><parent link="{parent}"/>'
                       f'<child link="{seg.link}"/><origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/>'
                       f'<axis xyz="{_f(seg.axis)}"/><limit lower="{lo:.9g}" upper="{hi:.9g}" '
                       f'effort="2" velocity="2"/>{mimic}</joint>')
            parent, xyz, rpy = seg.link, (0.0, 0.0, seg.length), (0.0, 0.0, 0.0)
        if finger.tip_frame:
            out.append(f'<link name="{finger.tip_frame}"/>')
            out.append(f'<joint name="{finger.tip_frame}_fixed" type="fixed"><parent link='
                       f'"{parent}"/><child link="{finger.tip_frame}"/><origin xyz="{_f(xyz)}" '
                       'rpy="0 0 0"/></joint>')
    out += design.extra
    out.append("</robot>")
    return "\n".join(out) + "\n"


def _chain(prefix: str, lengths, flex_axis=(0, 1, 0), flex=(0, 90), abduction=None,
           mimic_last=0, names=None) -> list[Segment]:
    segs = []
    if abduction is not None:
        segs.append(Segment(f"{prefix}_j0", f"{prefix}_base", (1, 0, 0), abduction, 0.012))
    for k, length in enumerate(lengths):
        joint = f"{prefix}_j{k + 1}" if names is None else names[k]
        leader = segs[-1].joint if segs and k >= len(lengths) - mimic_last else None
        segs.append(Segment(joint, f"{prefix}_link{k + 1}", flex_axis, flex, length,
                            mimic=(leader, 1.0) if leader else None))
    return segs


def _thumb_rpy(up: float) -> tuple[float, float, float]:
    """Degrees rpy of a thumb base pointing out to the +y side and ``up`` toward the fingers,
    its y axis (the flexion axis) set so that positive flexion curls it out of the palm."""
    z = np.array([0.0, np.cos(np.radians(up)), np.sin(np.radians(up))])
    x = np.array([1.0, 0.0, 0.0])
    rot = np.column_stack([x, np.cross(z, x), z])
    return tuple(float(np.degrees(v)) for v in matrix_to_rpy(rot))


def claw3() -> HandDesign:
    """Three fingers (one opposing two), fingers along +x, palm facing -z, negative closing."""
    neg = (0, -1, 0)
    fingers = [
        Finger((0.0, 0.0, 0.02), (0.0, -60.0, 180.0),
               _chain("fa", [0.05, 0.04], neg, (-90, 0), mimic_last=1), "fa_tip"),
        Finger((0.0, 0.025, 0.1), (0, 0, 0),
               _chain("fb", [0.05, 0.04], neg, (-90, 0), abduction=(-20, 20), mimic_last=1),
               "fb_tip"),
        Finger((0.0, -0.025, 0.1), (0, 0, 0),
               _chain("fc", [0.05, 0.04], neg, (-90, 0), abduction=(-20, 20), mimic_last=1),
               "fc_tip"),
    ]
    for f in fingers:
        for s in f.segments:
            s.radius = 0.01
    return HandDesign("claw3", "claw_palm", (0.03, 0.085, 0.1), fingers, turn=(0, 90, 0),
                      shape="box", base_link="claw_base")


def quad4() -> HandDesign:
    """Four fingers, Allegro-like numbered links; a side thumb on a rotation joint; meshes."""
    def numbered(first: int, lengths, abduction=(-25, 25)) -> list[Segment]:
        segs = [Segment(f"joint_{first}", f"link_{first}", (1, 0, 0), abduction, 0.015)]
        for k, length in enumerate(lengths):
            segs.append(Segment(f"joint_{first + k + 1}", f"link_{first + k + 1}", (0, 1, 0),
                                (-10, 95), length, radius=0.0095))
        return segs

    thumb = [Segment("joint_12", "link_12", (0, 0, -1), (0, 95), 0.02, radius=0.01),
             Segment("joint_13", "link_13", (0, 1, 0), (-10, 90), 0.045, radius=0.0095),
             Segment("joint_14", "link_14", (0, 1, 0), (-10, 90), 0.035, radius=0.0095)]
    fingers = [
        Finger((0.0, 0.035, 0.1), (0, 0, 0), numbered(0, [0.05, 0.035, 0.03])),
        Finger((0.0, 0.0, 0.1), (0, 0, 0), numbered(4, [0.05, 0.035, 0.03])),
        Finger((0.0, -0.035, 0.1), (0, 0, 0), numbered(8, [0.05, 0.035, 0.03])),
        Finger((0.0, 0.05, 0.035), _thumb_rpy(50.0), thumb),
    ]
    return HandDesign("quad4", "palm_link", (0.03, 0.1, 0.1), fingers, shape="mesh")


def penta5() -> HandDesign:
    """Five fingers, Shadow-like names, fingers along +y, two mimic joints per finger."""
    def finger(prefix: str, y: float, z: float, lengths) -> Finger:
        return Finger((0.0, y, z), (0, 0, 0),
                      _chain(prefix, lengths, abduction=(-20, 20), mimic_last=2,
                             names=[f"{prefix}_j3", f"{prefix}_j2", f"{prefix}_j1"]))

    thumb = [Segment("th_j5", "th_base", (0, 0, 1), (-60, 60), 0.015, radius=0.011),
             Segment("th_j4", "th_proximal", (0, 1, 0), (0, 75), 0.045, radius=0.011),
             Segment("th_j3", "th_middle", (0, 1, 0), (0, 75), 0.035, radius=0.01)]
    fingers = [finger("ff", 0.033, 0.1, [0.045, 0.028, 0.022]),
               finger("mf", 0.011, 0.104, [0.048, 0.03, 0.023]),
               finger("rf", -0.011, 0.1, [0.045, 0.028, 0.022]),
               finger("lf", -0.033, 0.092, [0.037, 0.022, 0.02]),
               Finger((0.0, 0.045, 0.03), _thumb_rpy(40.0), thumb)]
    for f in fingers:
        for s in f.segments:
            s.radius = min(s.radius, 0.0095)
    return HandDesign("penta5", "palm", (0.03, 0.09, 0.1), fingers, turn=(-90, 0, 0))


DESIGNS = {"claw3": claw3, "quad4": quad4, "penta5": penta5}


def write_fixture(name: str, root: Path) -> Path:
    """Write one fixture hand under ``root`` and return its URDF path (a mesh hand keeps its
    URDF in ``root/NAME/urdf`` and its meshes in ``root/NAME/meshes``, as a ROS package)."""
    design = DESIGNS[name]()
    folder = Path(root) / name
    urdf_dir = folder / "urdf" if design.shape == "mesh" else folder
    urdf_dir.mkdir(parents=True, exist_ok=True)
    path = urdf_dir / f"{name}.urdf"
    path.write_text(design_urdf(design, folder))
    return path


if __name__ == "__main__":
    for n in DESIGNS:
        print(write_fixture(n, Path(sys.argv[1] if len(sys.argv) > 1 else ".")))
