"""RerunWriter writes a complete .rrd whose entities and values read back unchanged."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from rerun.chunk import RrdReader
from scipy.spatial.transform import Rotation

from graspsim.errors import GraspSimError
from graspsim.log.geometry import urdf_link_meshes
from graspsim.log.rerun_writer import RerunWriter
from graspsim.scene import load_object

URDF = """<?xml version="1.0"?>
<robot name="toy">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="palm">
    <visual><origin xyz="0 0 0.01"/><geometry><box size="0.08 0.06 0.02"/></geometry>
      <material name="blue"/></visual>
  </link>
  <link name="finger/1">
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><capsule radius="0.008" length="0.03"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material></visual>
    <visual><geometry><sphere radius="0.009"/></geometry></visual>
  </link>
  <link name="sensor"/>
</robot>
"""


def read_entities(path: Path) -> dict[str, list]:
    """entity path -> list of pyarrow record batches (recording store only)."""
    reader = RrdReader(str(path))
    out: dict[str, list] = {}
    for chunk in reader.stream(store=reader.recordings()[0]).to_chunks():
        out.setdefault(str(chunk.entity_path), []).append(chunk.to_record_batch())
    return out


def column(batches, name):
    values = []
    for b in batches:
        if name in b.schema.names:
            values += b.column(name).to_pylist()
    return values


@pytest.fixture()
def toy_urdf(tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(URDF)
    return path


def test_link_meshes_from_a_urdf(toy_urdf):
    meshes = {m.link: m for m in urdf_link_meshes(toy_urdf)}
    assert set(meshes) == {"palm", "finger/1"}  # "sensor" has no visual
    palm = meshes["palm"]
    assert palm.rgba == (0, 0, 1, 1)
    assert np.allclose(palm.vertices.min(axis=0), (-0.04, -0.03, 0.0), atol=1e-6)
    finger = meshes["finger/1"]
    assert finger.rgba == (1, 0, 0, 1) and finger.vertices[:, 2].max() == pytest.approx(0.043)


def test_shipped_hand_urdfs_have_link_meshes():
    from graspsim.assets import data_dir

    for urdf in sorted(data_dir("models").glob("*/hand.urdf")):
        meshes = urdf_link_meshes(urdf)
        assert len(meshes) >= 5, urdf
        assert all(len(m.faces) > 0 for m in meshes)


def test_recording_round_trip(tmp_path, toy_urdf):
    path = tmp_path / "run.rrd"
    rng = np.random.default_rng(0)
    n = 30
    translations = rng.normal(size=(n, 3))
    rotations = Rotation.random(n, random_state=1)
    angles = rng.uniform(-1, 1, size=(n, 2))
    can = load_object("can_66", write_urdf=False)
    with RerunWriter(path, recording_id="trial-1") as sink:
        links = sink.add_hand("toy", toy_urdf)
        assert links == ("palm", "finger/1")
        sink.set_object("toy", can)
        sink.text("phase: close")
        for i in range(n):
            sink.set_time(i, i / 240)
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = rotations[i].as_matrix(), translations[i]
            sink.link_poses("toy", {"palm": pose, "finger/1": (translations[i],
                                                                rotations[i].as_quat())})
            sink.object_pose("toy", translations[i] * 2, [0, 0, 0, 1])
            sink.joint_angles("human", ["index.mcp", "index.pip"], angles[i])
            sink.probabilities({"power": 0.7, "hook": 0.3})
        sink.contacts("toy", [[0, 0, 0.1], [0, 0.01, 0.1]], [[0, 0, 1], [0, 0, 1]], [2.0, 5.0])
        sink.result("toy", {"success": False, "reason": "slipped_in_lift", "grasp_type": "power",
                            "object": "can_66", "quality": {"epsilon": 0.12}})
    entities = read_entities(path)
    assert RrdReader(str(path)).recordings()[0].recording_id == "trial-1"

    # static geometry
    palm_mesh = entities["/world/toy/links/palm/visual"]
    assert len(column(palm_mesh, "Mesh3D:vertex_positions")[0]) == 8
    assert "/world/toy/links/finger_1/visual" in entities
    can_mesh = column(entities["/world/toy/object/mesh"], "Mesh3D:vertex_positions")[0]
    assert len(can_mesh) == len(can.trimesh().vertices)

    # link transforms over both timelines, values as sent
    palm = entities["/world/toy/links/palm"]
    assert column(palm, "step") == list(range(n))
    got = np.array([row[0] for row in column(palm, "Transform3D:translation")])
    assert np.allclose(got, translations)
    quat = np.array([row[0] for row in column(palm, "Transform3D:quaternion")])
    assert np.allclose(np.abs(np.sum(quat * rotations.as_quat(), axis=1)), 1.0)
    nanos = [t for b in palm for t in b.column("sim_time").cast(pa.int64()).to_pylist()]
    assert np.allclose(np.array(nanos) * 1e-9, np.arange(n) / 240, atol=1e-9)
    obj = np.array([r[0] for r in column(entities["/world/toy/object"],
                                         "Transform3D:translation")])
    assert np.allclose(obj, translations * 2)

    # scalars
    pip = [r[0] for r in column(entities["/joints/human/index.pip"], "Scalars:scalars")]
    assert np.allclose(pip, angles[:, 1])
    power = [r[0] for r in column(entities["/classifier/power"], "Scalars:scalars")]
    assert np.allclose(power, 0.7) and len(power) == n
    assert [r[0] for r in column(entities["/results/toy/success"], "Scalars:scalars")] == [0.0]

    # contacts and text
    contacts = entities["/world/toy/contacts"]
    assert len(column(contacts, "Points3D:positions")[0]) == 2
    arrows = np.array(column(contacts, "Arrows3D:vectors")[0])
    assert np.allclose(arrows[:, 2], [2.0 / 50, 5.0 / 50])
    texts = [r[0] for r in column(entities["/log"], "TextLog:text")]
    assert "phase: close" in texts
    assert any("slipped_in_lift" in t and "can_66" in t for t in texts)


def test_blueprint_and_complete_file(tmp_path, toy_urdf):
    path = tmp_path / "bp.rrd"
    sink = RerunWriter(path)
    sink.add_hand("sah", toy_urdf)
    sink.add_hand("bh3", toy_urdf)
    sink.set_time(0, 0.0)
    sink.joint_angles("human", ["a"], [0.1])
    sink.joint_angles("sah", ["b"], [0.2])
    sink.close()
    sink.close()  # idempotent
    with pytest.raises(GraspSimError):
        sink.scalar("x", 1.0)
    reader = RrdReader(str(path))
    origins, names = set(), set()
    for chunk in reader.stream(store=reader.blueprints()[0]).to_chunks():
        batch = chunk.to_record_batch()
        for col, dest in (("ViewBlueprint:space_origin", origins),
                          ("ViewBlueprint:display_name", names)):
            if col in batch.schema.names:
                dest.update(v[0] for v in batch.column(col).to_pylist() if v)
    assert {"world/sah", "world/bh3", "joints/human", "joints/sah", "classifier",
            "log"} <= origins
    assert {"sah", "bh3", "class probabilities", "phases and results"} <= names
    rerun_exe = Path(sys.executable).parent / "rerun"
    verify = subprocess.run([str(rerun_exe), "rrd", "verify", str(path)], capture_output=True,
                            text=True)
    assert verify.returncode == 0, verify.stderr


def test_joint_angle_length_mismatch(tmp_path):
    with RerunWriter(tmp_path / "x.rrd") as sink, pytest.raises(GraspSimError):
        sink.joint_angles("sah", ["a", "b"], [0.1])


def test_whole_trajectory_columns_match_kinematics(tmp_path):
    from graspsim.hands import load_hand
    from graspsim.hands.kinematics import HandKinematics

    hand = load_hand("bh3")
    q = np.linspace(hand.lower, hand.upper, 12)
    poses = HandKinematics(hand).link_poses(q)
    steps, times = np.arange(12) * 4, np.arange(12) * 4 / 240
    path = tmp_path / "bh3.rrd"
    with RerunWriter(path) as sink:
        links = sink.add_hand("bh3", hand.urdf_path)
        assert set(links) <= set(poses)
        sink.link_pose_columns("bh3", steps, times, poses)
        sink.joint_angle_columns("bh3", hand.joint_names, steps, times, q)
    entities = read_entities(path)
    tip = hand.fingers[0].tip_link
    got = np.array([r[0] for r in column(entities[f"/world/bh3/links/{tip}"],
                                         "Transform3D:translation")])
    assert np.allclose(got, poses[tip][:, :3, 3], atol=1e-6)
    assert column(entities[f"/world/bh3/links/{tip}"], "step") == steps.tolist()
    first = hand.joint_names[0]
    got_q = [r[0] for r in column(entities[f"/joints/bh3/{first}"], "Scalars:scalars")]
    assert np.allclose(got_q, q[:, 0])
