"""Principal axes of link inertias: the written URDF must not depend on LAPACK's choice."""

import numpy as np
import pytest

from graspsim.model import geometry
from graspsim.model.geometry import principal_axes


def _inertia(moments, rng):
    rot = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    return rot @ np.diag(moments) @ rot.T


@pytest.mark.parametrize("moments", [(1.0, 3.0, 3.0), (2.0, 2.0, 5.0)])
def test_equal_moments_give_the_same_axes_whichever_basis_eigh_returns(moments, monkeypatch):
    inertia = _inertia(moments, np.random.default_rng(3))
    expected_moments, expected = principal_axes(inertia)
    true_eigh = np.linalg.eigh

    def spun(a):  # another valid eigenbasis: the degenerate plane turned by 0.7 rad
        m, v = true_eigh(a)
        k = 1 if moments[1] == moments[2] else 0
        c, s = np.cos(0.7), np.sin(0.7)
        v = v.copy()
        v[:, k], v[:, k + 1] = c * v[:, k] + s * v[:, k + 1], -s * v[:, k] + c * v[:, k + 1]
        return m, v

    monkeypatch.setattr(geometry.np.linalg, "eigh", spun)
    got_moments, got = principal_axes(inertia)
    np.testing.assert_allclose(got_moments, expected_moments)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    np.testing.assert_allclose(got @ np.diag(got_moments) @ got.T, inertia, atol=1e-12)
    assert np.linalg.det(got) == pytest.approx(1.0)


def test_distinct_moments_keep_their_axes():
    inertia = _inertia((1.0, 2.0, 4.0), np.random.default_rng(5))
    moments, axes = principal_axes(inertia)
    np.testing.assert_allclose(axes @ np.diag(moments) @ axes.T, inertia, atol=1e-12)
    np.testing.assert_allclose(moments, (1.0, 2.0, 4.0))


def test_a_half_turn_reads_plus_pi_whatever_the_sign_of_zero():
    from graspsim.model.transforms import matrix_to_rpy

    half = np.diag([1.0, -1.0, -1.0])
    for zero in (0.0, -0.0, -1e-13):
        rot = half.copy()
        rot[2, 1] = zero
        assert matrix_to_rpy(rot)[0] == pytest.approx(np.pi, abs=1e-12)
