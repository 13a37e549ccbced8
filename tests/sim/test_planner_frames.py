"""The rule plan follows the object's geometry, not the frame its file was written in.

One mesh (a can, a box, a standing plate) written with its origin at its centroid, at its
base, at a corner and 6-8 mm off its axis, and yawed by 30 deg; each loaded through graspsim's
own object loading, as a mesh object (which recentres it) and as a referenced URDF (which keeps
the file's frame). Each must get the same grasp relative to the mesh.
"""

import numpy as np
import pytest
import trimesh
import yaml
from scipy.spatial.transform import Rotation

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.scene.geometry import declared_com, rest_geometry
from graspsim.sim.planner import APPROACH, rule_plan

FRICTION = {"lateral": 0.8, "spinning": 0.002, "rolling": 0.0001}
HANDS = ("human", "bh3", "sah")
#: centred meshes; the can is 102 mm tall (the scanned can of issue 20)
SHAPES = {
    "can": lambda: trimesh.creation.cylinder(radius=0.033, height=0.102, sections=64),
    "box": lambda: trimesh.creation.box((0.06, 0.09, 0.07)),
    "plate": lambda: trimesh.creation.box((0.07, 0.006, 0.05)),
}
YAW = np.radians(30.0)
#: (yaw, where the file's origin sits, as a function of the centred mesh's bounds)
VARIANTS = {
    "base": (0.0, lambda lo, hi: np.array([0.0, 0.0, lo[2]])),
    "corner": (0.0, lambda lo, hi: lo),
    "off_axis": (0.0, lambda lo, hi: np.array([0.006, -0.005, 0.0])),  # 7.8 mm
    "yawed": (YAW, lambda lo, hi: np.zeros(3)),
    "yawed_corner": (YAW, lambda lo, hi: lo),
}


def write_object(folder, mesh, kind, com_line=""):
    """An object folder holding mesh.obj: ``mesh`` as object.yaml, or ``urdf`` via thing.urdf."""
    folder.mkdir(parents=True)
    mesh.export(folder / "mesh.obj")
    data = {"name": folder.name, "friction": FRICTION, "grasp_types": ["power"]}
    if kind == "mesh":
        data.update(shape={"type": "mesh", "file": "mesh.obj"}, mass=0.2)
    else:
        (folder / "thing.urdf").write_text(
            f'<robot name="{folder.name}"><link name="body"><inertial>{com_line}'
            '<mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" '
            'izz="1e-4"/></inertial><collision><geometry><mesh filename="mesh.obj"/>'
            "</geometry></collision></link></robot>")
        data.update(shape={"type": "urdf", "file": "thing.urdf"})
    (folder / "object.yaml").write_text(yaml.safe_dump(data))
    return load_object(folder)


def known_frame(obj, reference_vertices, yaw):
    """World-from-reference-mesh 4x4 of a loaded variant, from the yaw the test applied."""
    xyz, quat = obj.rest_pose
    world = Rotation.from_quat(quat).apply(obj.trimesh().vertices) + np.asarray(xyz)
    rot = Rotation.from_euler("z", yaw).as_matrix()
    back = world @ rot  # rows: rot.T @ v
    shift = (back.min(0) + back.max(0)) / 2 - (reference_vertices.min(0)
                                               + reference_vertices.max(0)) / 2
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rot, rot @ shift
    return out


def relative(plan, frame):
    """Palm position, orientation and approach of a plan in a frame."""
    inv = np.linalg.inv(frame)
    pos = inv[:3, :3] @ plan.palm_position + inv[:3, 3]
    rot = Rotation.from_matrix(inv[:3, :3] @ Rotation.from_quat(plan.palm_orientation).as_matrix())
    return pos, rot, inv[:3, :3] @ plan.approach


@pytest.fixture(scope="module")
def hands():
    return {h: load_hand(h) for h in HANDS}


@pytest.mark.parametrize("kind", ["mesh", "urdf"])
@pytest.mark.parametrize("shape", list(SHAPES))
def test_same_grasp_relative_to_the_mesh_wherever_the_origin_and_yaw(tmp_path, hands, shape,
                                                                    kind):
    ref_mesh = SHAPES[shape]()
    ref_v = np.asarray(ref_mesh.vertices)
    reference = write_object(tmp_path / "ref", ref_mesh, kind)
    ref_frame = known_frame(reference, ref_v, 0.0)
    lo, hi = ref_v.min(0), ref_v.max(0)
    for name, (yaw, origin) in VARIANTS.items():
        moved = ref_mesh.copy()
        moved.apply_transform(trimesh.transformations.rotation_matrix(yaw, [0, 0, 1]))
        moved.apply_translation(-origin(lo, hi))
        obj = write_object(tmp_path / name, moved, kind)
        # a can has no yaw of its own: its frame keeps the world's axes, as the rule does
        frame = known_frame(obj, ref_v, 0.0 if shape == "can" else yaw)
        for h, hand in hands.items():
            for grasp in APPROACH:
                want = relative(rule_plan(hand, reference, grasp), ref_frame)
                got = relative(rule_plan(hand, obj, grasp), frame)
                where = f"{shape}/{kind}/{name}/{h}/{grasp}"
                assert np.linalg.norm(got[0] - want[0]) < 1e-3, where
                assert np.degrees((got[1].inv() * want[1]).magnitude()) < 1.0, where
                assert np.linalg.norm(got[2] - want[2]) < 0.02, where


def test_a_urdf_framed_at_the_base_gets_the_centred_plan(tmp_path, hands):
    """A URDF framed at the can's base (com there too, undeclared) gets the centred plan."""
    mesh = SHAPES["can"]()
    centred = write_object(tmp_path / "centred", mesh, "urdf")
    based = mesh.copy()
    based.apply_translation([0.0, 0.0, 0.051])
    based = write_object(tmp_path / "based", based, "urdf")
    assert np.allclose(based.com, 0.0)  # the URDF's <inertial> has no <origin>: com at the base
    assert declared_com(based) is None
    for hand in hands.values():
        a, b = rule_plan(hand, centred, "cylindrical"), rule_plan(hand, based, "cylindrical")
        assert np.linalg.norm(a.palm_position - b.palm_position) < 1e-6


def test_a_declared_com_is_the_target_and_the_stand_off_is_from_the_surface(tmp_path, hands):
    mesh = SHAPES["can"]()
    plain = write_object(tmp_path / "plain", mesh, "urdf")
    declared = write_object(tmp_path / "declared", mesh, "urdf",
                            com_line='<origin xyz="0.005 0 -0.01"/>')
    assert declared_com(declared) == pytest.approx([0.005, 0.0, -0.01])
    geo = rest_geometry(declared)
    assert geo.centroid == pytest.approx(np.add(declared.rest_pose[0], [0.005, 0.0, -0.01]))
    for hand in hands.values():
        a, b = rule_plan(hand, plain, "cylindrical"), rule_plan(hand, declared, "cylindrical")
        assert np.allclose(a.approach, [-1.0, 0.0, 0.0])  # a standing can: from +x
        # the palm follows the com down, and stays as far from the can's side it comes at
        np.testing.assert_allclose(b.palm_position - a.palm_position, [0.0, 0.0, -0.01],
                                   atol=1e-9)
