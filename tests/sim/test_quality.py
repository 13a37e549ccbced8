"""Grasp quality (L1 epsilon, volume, force closure) on configurations with known answers."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.sim.quality import contact_wrenches, grasp_quality, hull_epsilon

R = 0.04  # sphere radius = max_radius


def on_sphere(dirs, mu, radius=R, **kw):
    d = np.asarray(dirs, dtype=float)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return grasp_quality(radius * d, -d, np.zeros(3), radius, mu, **kw)


EQUATOR3 = [[math.cos(a), math.sin(a), 0.0] for a in 2 * math.pi * np.arange(3) / 3]
TETRA = [[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]


# --- the hull core on polytopes whose epsilon and volume are known in closed form


def test_hull_epsilon_2d_polygons():
    square = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]], float)
    assert hull_epsilon(square) == pytest.approx((1.0, 4.0))
    diamond = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], float)
    assert hull_epsilon(diamond) == pytest.approx((1 / math.sqrt(2), 2.0))
    shifted = square + [0.5, 0.0]  # nearest edge is now x = -0.5
    assert hull_epsilon(shifted)[0] == pytest.approx(0.5)
    outside = square + [1.5, 0.0]
    assert hull_epsilon(outside)[0] == -1.0 and hull_epsilon(outside)[1] == pytest.approx(4.0)
    hexagon = np.array([[math.cos(a), math.sin(a)] for a in np.arange(6) * math.pi / 3])
    assert hull_epsilon(hexagon)[0] == pytest.approx(math.sqrt(3) / 2)


def test_hull_epsilon_6d_cross_polytope_and_cube():
    cross = np.vstack([np.eye(6), -np.eye(6)])
    eps, vol = hull_epsilon(cross)
    assert eps == pytest.approx(1 / math.sqrt(6)) and vol == pytest.approx(2**6 / math.factorial(6))
    cube = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T
    assert hull_epsilon(cube) == pytest.approx((1.0, 64.0))


def test_flat_input_is_not_force_closure():
    flat = np.hstack([np.random.default_rng(0).normal(size=(30, 5)), np.zeros((30, 1))])
    assert hull_epsilon(flat) == (-1.0, 0.0)
    assert hull_epsilon(np.eye(6)) == (-1.0, 0.0)  # too few points for a 6-D hull


# --- grasps


def test_wrench_of_one_edge_by_hand():
    w = contact_wrenches([[0.0, 0.0, 0.02]], [[0.0, 0.0, -1.0]], [0, 0, 0], 0.02, mu=0.5,
                         n_edges=4)
    assert w.shape == (4, 6)
    assert np.allclose(w[:, 2], -1.0)  # unit normal force
    assert np.allclose(np.linalg.norm(w[:, :2], axis=1), 0.5)  # tangential part = mu
    # torque / max_radius = (p x f) / 0.02 = z_hat x f_t
    assert np.allclose(w[:, 3:5], np.cross([0, 0, 1.0], w[:, :3])[:, :2])
    assert np.allclose(w[:, 5], 0.0)


def test_two_antipodal_point_contacts_are_not_force_closure():
    # every wrench has zero torque about the contact line: the hull is 5-D, not 6-D
    q = on_sphere([[1, 0, 0], [-1, 0, 0]], mu=1.0)
    assert not q.force_closure
    assert q.epsilon == -1.0 and q.volume == 0.0 and q.n_contacts == 2


def test_two_antipodal_soft_contacts_are_force_closure():
    q = on_sphere([[1, 0, 0], [-1, 0, 0]], mu=1.0, torsion=0.005)
    assert q.force_closure and q.epsilon > 0 and q.volume > 0


def test_three_and_four_spread_contacts_on_a_sphere():
    three = on_sphere(EQUATOR3, mu=0.5)
    four = on_sphere(TETRA, mu=0.5)
    assert three.force_closure and three.epsilon > 0.1
    assert four.force_closure and four.epsilon > three.epsilon
    assert four.volume > three.volume > 0


def test_frictionless_contacts_are_never_force_closure():
    # on a sphere every normal passes through the centre: no torque at all
    rng = np.random.default_rng(3)
    q = on_sphere(rng.normal(size=(12, 3)), mu=0.0)
    assert not q.force_closure and q.epsilon == -1.0
    # on a cube, six frictionless face contacts cannot resist every torque either
    pts = np.array([[1, 0.3, 0], [-1, -0.3, 0], [0.2, 1, 0], [-0.2, -1, 0], [0, 0.1, 1],
                    [0, -0.1, -1]], float) * 0.03
    normals = -np.sign(pts) * (np.abs(pts) == np.abs(pts).max(axis=1, keepdims=True))
    assert not grasp_quality(pts, normals, np.zeros(3), 0.05, mu=0.0).force_closure


def test_contacts_on_one_side_are_not_force_closure():
    q = on_sphere([[1, 0, 0.1], [1, 0.1, 0], [1, -0.1, -0.1]], mu=0.5)
    assert not q.force_closure and q.epsilon == -1.0 and q.volume > 0


def test_epsilon_grows_with_friction():
    eps = [on_sphere(TETRA, mu).epsilon for mu in (0.1, 0.2, 0.4, 0.8)]
    assert all(b > a for a, b in zip(eps, eps[1:], strict=False))
    assert on_sphere(TETRA, 0.5, n_edges=16).epsilon >= on_sphere(TETRA, 0.5, n_edges=8).epsilon


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_epsilon_is_invariant_to_a_rigid_transform(seed):
    rng = np.random.default_rng(seed)
    d = np.asarray(TETRA, float) / math.sqrt(3) + rng.normal(scale=0.1, size=(4, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    points, normals = R * d, -d
    shift = rng.normal(size=3)
    base = grasp_quality(points, normals, np.zeros(3), R, 0.6)
    moved = grasp_quality(points + shift, normals, shift, R, 0.6)
    assert moved.epsilon == pytest.approx(base.epsilon, rel=1e-9)  # translation: exact
    assert moved.volume == pytest.approx(base.volume, rel=1e-9)
    # a rotation turns each 8-edge pyramid about its normal (the tangent basis is fixed to
    # world axes), so epsilon agrees only to the discretisation; it converges with more edges
    rot = Rotation.random(random_state=seed).as_matrix()
    for edges, tol in ((8, 0.05), (16, 0.02)):
        a = grasp_quality(points, normals, np.zeros(3), R, 0.6, n_edges=edges)
        b = grasp_quality(points @ rot.T + shift, normals @ rot.T, shift, R, 0.6, n_edges=edges)
        assert b.epsilon == pytest.approx(a.epsilon, rel=tol)


def test_epsilon_is_invariant_to_scale_when_max_radius_scales():
    small = on_sphere(TETRA, 0.5, radius=0.01)
    large = on_sphere(TETRA, 0.5, radius=0.5)
    assert small.epsilon == pytest.approx(large.epsilon, rel=1e-9)


def test_epsilon_is_the_radius_of_the_largest_inscribed_ball():
    from scipy.spatial import ConvexHull

    q = on_sphere(TETRA, 0.5)
    d = np.asarray(TETRA, float) / math.sqrt(3)
    w = contact_wrenches(R * d, -d, np.zeros(3), R, 0.5)
    u = np.random.default_rng(7).normal(size=(5000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    support = (u @ w.T).max(axis=1)  # h(u) >= epsilon in every direction ...
    assert support.min() >= q.epsilon - 1e-12
    facets = ConvexHull(w).equations
    nearest = facets[np.argmin(-facets[:, -1]), :-1]
    assert (w @ nearest).max() == pytest.approx(q.epsilon)  # ... and = epsilon at the facet


def test_no_contacts_and_bad_input():
    q = grasp_quality(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(3), 0.05, 0.5)
    assert q.n_contacts == 0 and q.epsilon == -1.0 and not q.force_closure
    with pytest.raises(ValueError):
        grasp_quality(np.zeros((2, 3)), np.zeros((3, 3)), np.zeros(3), 0.05, 0.5)
    with pytest.raises(ValueError):
        grasp_quality(np.zeros((1, 3)), [[0, 0, 1]], np.zeros(3), 0.0, 0.5)
