"""The hand's collision spheres: they cover each shape, and nothing else."""

import numpy as np
import pytest

from graspsim.hands import load_hand
from graspsim.hands.collision import SPACING, hand_collision_model, link_collisions
from graspsim.model.geometry import Geometry
from graspsim.model.transforms import transform


@pytest.mark.parametrize("name", ["sah", "bh3", "human"])
def test_every_collision_shape_has_spheres_in_its_link_and_clusters_are_contiguous(name):
    hand = load_hand(name)
    model = hand_collision_model(hand)
    shapes = link_collisions(hand)
    assert model.n_shapes == sum(len(v) for v in shapes.values())
    assert set(np.unique(model.shape)) == set(range(model.n_shapes))
    for c in range(len(model.cluster_shape)):
        own = slice(model.cluster_start[c], model.cluster_start[c + 1])
        assert np.all(model.shape[own] == model.cluster_shape[c])
        assert np.all(model.link[own] == model.cluster_link[c])
        reach = np.linalg.norm(model.centres[own] - model.cluster_centres[c], axis=1)
        assert np.all(reach + model.radii[own] <= model.cluster_radii[c] + 1e-12)
    assert np.all(np.diff(model.cluster_shape) >= 0)


def test_a_capsule_is_a_chain_of_spheres_inside_it_and_a_box_its_surface():
    from graspsim.hands.collision import shape_spheres

    capsule = Geometry("capsule", xyz=(0.0, 0.0, 0.01), rpy=(0.3, 0.0, 0.0), radius=0.01,
                       length=0.05)
    centres, radii = shape_spheres(capsule)
    local = (np.linalg.inv(transform(capsule.xyz, capsule.rpy))
             @ np.c_[centres, np.ones(len(centres))].T).T[:, :3]
    assert np.allclose(local[:, :2], 0.0) and np.allclose(radii, 0.01)
    assert local[:, 2].min() == pytest.approx(-0.025) and local[:, 2].max() == pytest.approx(0.025)
    assert np.diff(np.sort(local[:, 2])).max() <= SPACING + 1e-12
    box = Geometry("box", size=(0.03, 0.1, 0.14))
    points, r = shape_spheres(box)
    on_face = np.isclose(np.abs(points), [0.015, 0.05, 0.07], atol=1e-12).any(axis=1)
    assert on_face.all() and np.all(np.abs(points) <= [0.015, 0.05, 0.07])
    assert np.all(r == 0.0)
