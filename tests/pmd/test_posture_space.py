"""Posture spaces of the planner (seed 000 §IV.A): joints, m PMDs, eigengrasps from data."""

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.errors import GraspSimError, SpecError
from graspsim.hands import load_hand
from graspsim.pmd.basis import load_basis
from graspsim.pmd.posture_space import (
    default_grasp_recordings,
    eigen_space,
    joint_space,
    parse_posture_space,
    pmd_space,
    posture_space,
)


@pytest.fixture(scope="module")
def sah():
    return load_hand("sah")


@pytest.fixture(scope="module")
def eigen(sah):
    files = default_grasp_recordings()[::40]  # 10 of the 400: enough hold frames, fast
    return eigen_space(sah, 3, files)


def test_parse_names_and_refuses_unknown_spaces():
    assert parse_posture_space("joints") == ("joints", None)
    assert parse_posture_space("pmd:3") == ("pmd", 3)
    assert parse_posture_space("eigen:2") == ("eigen", 2)
    for bad in ("pmd", "pmd:0", "eigen:x", "synergy:3", "", "rule"):
        with pytest.raises(GraspSimError, match="--posture-space"):
            parse_posture_space(bad)


def test_pmd_space_is_the_fitted_basis_and_its_box(sah):
    space = posture_space(sah, "pmd:3")
    basis = load_basis(data_dir("models") / "sah" / "pmd")
    assert space.label == "pmd:3" and space.kind == "pmd" and space.dim == 3
    assert np.allclose(space.directions, basis.components[:3])
    assert np.allclose(space.origin, basis.origin)
    lo, hi = basis.box(3)
    assert np.allclose(space.low, lo) and np.allclose(space.high, hi)
    with pytest.raises(GraspSimError, match="M must be 1..13"):
        pmd_space(sah, 14)


def test_round_trip_inside_the_box_and_projection_onto_the_span(sah, eigen):
    rng = np.random.default_rng(7)
    for space in (posture_space(sah, "pmd:3"), eigen, joint_space(sah)):
        q = rng.uniform(space.low, space.high, (50, space.dim))
        h = space.origin + q @ space.directions
        inside = np.all((h >= space.joint_lower) & (h <= space.joint_upper), axis=1)
        assert inside.sum() >= 5, space.label
        # coordinates -> posture -> coordinates is the identity where no limit clips
        assert np.allclose(space.coordinates(space.posture(q[inside])), q[inside], atol=1e-9)
        # a projected posture lies in the span: projecting it again changes nothing
        x = rng.uniform(space.joint_lower, space.joint_upper, (20, len(space.joint_names)))
        once = space.origin + space.clip(space.coordinates(x)) @ space.directions
        again = space.origin + space.clip(space.coordinates(once)) @ space.directions
        assert np.allclose(once, again, atol=1e-9)
        assert np.all(space.posture(q * 10) >= space.joint_lower - 1e-12)
        assert np.all(space.coordinates(space.origin + space.clip(q * 10) @ space.directions)
                      <= space.high + 1e-9)


def test_joint_space_is_the_identity_over_the_limits(sah):
    space = joint_space(sah)
    assert space.dim == len(sah.independent_joints) == 13
    x = np.linspace(space.joint_lower, space.joint_upper, 5)
    assert np.allclose(space.project(x), x)
    assert np.allclose(space.low, space.joint_lower) and np.all(space.scale >= 0)


def test_eigengrasps_are_the_pca_of_hold_postures(sah, eigen):
    from graspsim.pmd.posture_space import grasp_postures

    h = grasp_postures(sah, default_grasp_recordings()[::40])
    assert len(h) > 100
    assert np.allclose(eigen.origin, h.mean(axis=0))
    d = eigen.directions
    assert np.allclose(d @ d.T, np.eye(3), atol=1e-9)
    q = eigen.coordinates(h)
    assert np.allclose(eigen.scale, q.std(axis=0))  # one step = the data's spread
    var = q.var(axis=0)
    assert np.all(np.diff(var) <= 1e-12)  # by decreasing variance
    held = np.all((q >= eigen.low) & (q <= eigen.high), axis=1).mean()
    assert 0.9 <= held < 0.95  # the 90 % box
    again = eigen_space(sah, 3, default_grasp_recordings()[::40])
    assert np.array_equal(again.directions, eigen.directions)  # deterministic


def test_a_hand_without_a_basis_is_refused_with_the_fix():
    with pytest.raises(SpecError, match="has no PMD basis .*graspsim pmd fit"):
        posture_space(load_hand("sah_pmd3"), "pmd:3")
    with pytest.raises(GraspSimError, match="no grasp recordings"):
        eigen_space(load_hand("sah"), 3, [])
