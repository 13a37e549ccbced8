"""The cheap no-closure certificate: an upper bound of the exact epsilon, never wrong."""

import numpy as np

from graspsim.sim.closure import epsilon_upper_bound
from graspsim.sim.quality import contact_wrenches, hull_epsilon


def _ring_wrenches(rng, k: int, edges: int) -> np.ndarray:
    """Wrenches of ``k`` contacts at random places on a 20 mm cylinder, pushing inward."""
    theta = rng.uniform(-np.pi, np.pi) + rng.normal(scale=1.2, size=k)
    z = rng.uniform(-0.03, 0.03, size=k)
    points = np.stack([0.02 * np.cos(theta), 0.02 * np.sin(theta), z], axis=1)
    normals = -np.stack([np.cos(theta), np.sin(theta), 0 * z], axis=1)
    return contact_wrenches(points, normals, np.zeros(3), 0.04, 0.8, edges, 0.0034)


def test_the_bound_is_above_the_exact_epsilon_and_certifies_only_true_non_closure():
    rng = np.random.default_rng(5)
    certified = closed = 0
    for _ in range(120):
        k = int(rng.integers(1, 6))
        w = _ring_wrenches(rng, k, edges=8)
        exact, _ = hull_epsilon(w)
        bound = epsilon_upper_bound(w)
        if exact > 0:
            assert bound >= exact - 1e-12
        if bound <= 1e-9:
            certified += 1
            assert exact <= 1e-9  # a certificate is never wrong
        closed += exact > 1e-9
    assert certified > 10 and closed > 10


def test_four_edge_cones_rank_grasps_as_eight_edge_cones_do():
    """SearchConfig.friction_edges = 4: the pyramid's epsilon orders force-closure grasps like
    the 8-edge cone's (rank correlation > 0.95) and never exceeds it (it is inscribed)."""
    from scipy.stats import spearmanr

    rng = np.random.default_rng(8)
    four, eight = [], []
    for _ in range(80):
        k = int(rng.integers(2, 6))
        theta = rng.uniform(-np.pi, np.pi) + rng.normal(scale=1.5, size=k)
        z = rng.uniform(-0.04, 0.04, size=k)
        points = np.stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z], axis=1)
        normals = -np.stack([np.cos(theta), np.sin(theta), 0 * z], axis=1)
        e4, _ = hull_epsilon(contact_wrenches(points, normals, np.zeros(3), 0.06, 0.8, 4, 0.0034))
        e8, _ = hull_epsilon(contact_wrenches(points, normals, np.zeros(3), 0.06, 0.8, 8, 0.0034))
        if e4 > 0 and e8 > 0:
            four.append(e4)
            eight.append(e8)
    assert len(four) > 30
    assert spearmanr(four, eight).statistic > 0.95
    assert np.all(np.array(four) <= np.array(eight) + 1e-9)


def test_the_refined_bound_lies_between_the_exact_epsilon_and_the_plain_bound():
    from graspsim.sim.closure import refined_upper_bound

    rng = np.random.default_rng(9)
    tighter = 0
    for _ in range(60):
        k = int(rng.integers(2, 6))
        theta = rng.uniform(-np.pi, np.pi) + rng.normal(scale=1.5, size=k)
        z = rng.uniform(-0.04, 0.04, size=k)
        points = np.stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z], axis=1)
        normals = -np.stack([np.cos(theta), np.sin(theta), 0 * z], axis=1)
        w = contact_wrenches(points, normals, np.zeros(3), 0.06, 0.8, 4, 0.0034)
        exact, _ = hull_epsilon(w)
        plain, refined = epsilon_upper_bound(w), refined_upper_bound(w)
        assert refined <= plain + 1e-12
        if exact > 0:
            assert refined >= exact - 1e-12
        tighter += refined < plain - 1e-6
    assert tighter > 30


def test_the_joggled_hull_gives_the_plain_hulls_epsilon():
    from graspsim.sim.closure import exact_epsilon

    rng = np.random.default_rng(10)
    for _ in range(40):
        k = int(rng.integers(1, 6))
        theta = rng.uniform(-np.pi, np.pi) + rng.normal(scale=1.5, size=k)
        z = rng.uniform(-0.04, 0.04, size=k)
        points = np.stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z], axis=1)
        normals = -np.stack([np.cos(theta), np.sin(theta), 0 * z], axis=1)
        w = contact_wrenches(points, normals, np.zeros(3), 0.06, 0.8, 4, 0.0034)
        plain, _ = hull_epsilon(w)
        plain = plain if plain > 1e-9 else -1.0
        assert abs(exact_epsilon(w) - plain) < 1e-9
        assert exact_epsilon(w) == exact_epsilon(w.copy())


def test_the_batched_refinement_gives_each_sets_own_refined_bound():
    from graspsim.sim.closure import refined_upper_bound, refined_upper_bounds

    rng = np.random.default_rng(11)
    sets = []
    for _ in range(25):
        k = int(rng.integers(2, 7))  # sets of different sizes in one batch (padded)
        theta = rng.uniform(-np.pi, np.pi) + rng.normal(scale=1.5, size=k)
        z = rng.uniform(-0.04, 0.04, size=k)
        points = np.stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z], axis=1)
        normals = -np.stack([np.cos(theta), np.sin(theta), 0 * z], axis=1)
        sets.append(contact_wrenches(points, normals, np.zeros(3), 0.06, 0.8, 4, 0.0034))
    batched = refined_upper_bounds(sets)
    alone = np.array([refined_upper_bound(w) for w in sets])
    np.testing.assert_allclose(batched, alone, rtol=0, atol=1e-12)
    assert len(set(np.round(alone, 9))) > 20  # the sets differ: the test compares something


def test_the_separation_bound_is_above_the_exact_epsilon_and_certifies_what_the_plain_misses():
    """Frank-Wolfe directions: every bound is >= the hull's epsilon, a certificate (bound <= 0)
    only for grasps without closure, and it certifies grasps the 268 directions do not."""
    from graspsim.sim.closure import separation_bounds

    rng = np.random.default_rng(11)
    sets, exact, plain = [], [], []
    for _ in range(150):
        k = int(rng.integers(2, 6))
        w = _ring_wrenches(rng, k, edges=4)
        sets.append(w)
        exact.append(hull_epsilon(w)[0])
        plain.append(epsilon_upper_bound(w))
    exact, plain = np.array(exact), np.array(plain)
    bounds = separation_bounds(sets)
    closed = exact > 0
    assert closed.sum() > 20
    assert np.all(bounds[closed] >= exact[closed] - 1e-12)
    certified = bounds <= 1e-9
    assert np.all(exact[certified] <= 1e-9)  # never wrong
    # most grasps without closure certified, and some the plain directions left uncertain
    assert certified.sum() >= 0.8 * (exact <= 1e-9).sum()
    assert (certified & (plain > 1e-9)).sum() >= 5
    # each set's bound is its own: a batch of one gives the same as the whole batch
    assert all(separation_bounds([sets[i]])[0] == bounds[i] for i in range(0, 150, 15))
