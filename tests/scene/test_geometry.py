"""Object geometry at rest: footprint axes, volume centroid, the shipped objects' frames."""

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.scene import list_objects, load_object
from graspsim.scene.geometry import declared_com, footprint_yaw, rest_geometry, volume_centroid


def test_footprint_axes_of_a_yawed_rectangle_and_of_round_shapes():
    rng = np.random.default_rng(3)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float) * 0.07
    rect = np.array([[0, 0], [0.09, 0], [0.09, 0.03], [0, 0.03]])
    for pts in (square, rect):
        for deg in (-40.0, -10.0, 0.0, 30.0, 44.0):
            t = np.radians(deg)
            rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
            cloud = np.vstack([pts, pts.mean(0) + 0.3 * (rng.random((20, 2)) - 0.5) * 0.03])
            assert footprint_yaw(cloud @ rot.T + [0.2, -0.1]) == pytest.approx(t, abs=1e-9)
    circle = np.column_stack([np.cos(np.linspace(0, 6.2, 40)), np.sin(np.linspace(0, 6.2, 40))])
    assert footprint_yaw(0.03 * circle @ Rotation.from_euler("z", 0.3).as_matrix()[:2, :2]) == 0
    assert footprint_yaw(np.zeros((5, 2))) == 0.0  # no area: no axes


def test_volume_centroid_is_not_the_vertex_mean():
    # a cylinder with its cap vertices crowded on one side: the volume does not move
    mesh = trimesh.creation.cylinder(radius=0.03, height=0.1, sections=32)
    mesh.apply_translation([0.01, -0.02, 0.05])
    extra = trimesh.creation.box((0.001, 0.001, 0.001))
    extra.apply_translation([0.04, 0.0, 0.05])
    np.testing.assert_allclose(volume_centroid(mesh.vertices, mesh.faces), [0.01, -0.02, 0.05],
                               atol=1e-12)
    both = trimesh.util.concatenate([mesh, extra])
    assert np.linalg.norm(volume_centroid(both.vertices, both.faces) - [0.01, -0.02, 0.05]) < 1e-4
    assert np.linalg.norm(both.vertices.mean(0) - [0.01, -0.02, 0.05]) > 1e-3


@pytest.mark.parametrize("name", ["box_70", "card", "handle_bar", "can_66", "bag_handle"])
def test_shipped_objects_keep_the_world_axes_and_their_origin(name):
    obj = load_object(name)
    geo = rest_geometry(obj)
    assert geo.yaw == 0.0 and np.array_equal(geo.axes, np.eye(3))
    assert declared_com(obj) is None
    np.testing.assert_allclose(geo.centroid, obj.rest_pose[0], atol=1e-9)
    np.testing.assert_allclose(geo.extents, obj.size, atol=1e-9)


def test_every_shipped_object_is_world_aligned():
    for name in list_objects():
        assert rest_geometry(load_object(name)).yaw == 0.0, name


def test_a_yawed_box_gets_its_own_sides():
    box = trimesh.creation.box((0.06, 0.09, 0.07))
    box.apply_transform(trimesh.transformations.rotation_matrix(np.radians(30), [0, 0, 1]))

    class Obj:  # what rest_geometry reads of an ObjectSpec
        shape_type = "mesh"
        rest_pose = ((0.1, 0.2, 0.035), (0.0, 0.0, 0.0, 1.0))

        @staticmethod
        def trimesh():
            return box.copy()

    geo = rest_geometry(Obj)
    assert np.degrees(geo.yaw) == pytest.approx(30.0, abs=1e-6)
    np.testing.assert_allclose(geo.extents, [0.06, 0.09, 0.07], atol=1e-9)
    np.testing.assert_allclose(geo.centroid, [0.1, 0.2, 0.035], atol=1e-12)
    frame = geo.frame()
    np.testing.assert_allclose(frame[:3, :3] @ [1, 0, 0], geo.axes[:, 0])
