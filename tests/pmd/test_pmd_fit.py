"""PMD basis: PCA against a known basis, mode origin, the 90 % box, projection round trip,
storage with validation, and fitting from a synthetic session through a hand's mapping."""

import json

import numpy as np
import pytest

from graspsim.errors import RecordingError, SpecError
from graspsim.hands import load_hand
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.basis import line_angle_deg, load_basis
from graspsim.pmd.fit import (
    box_multiples,
    fit_basis,
    in_limits,
    independent_limits,
    load_samples,
    map_unclipped,
    mode_origin,
    pca,
)
from graspsim.pmd.protocol import ProtocolParams
from graspsim.pmd.synthetic import write_pmd_session


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    out = tmp_path_factory.mktemp("pmd_session")
    write_pmd_session(out, 1, 7, ProtocolParams(scale=4e-5))
    return out


@pytest.fixture(scope="module")
def sah_mapping():
    return compile_mapping(load_hand("sah"))


@pytest.fixture(scope="module")
def basis(session, sah_mapping):
    return fit_basis(sah_mapping, load_samples([session], sah_mapping.source_names))


def _random_rotation(rng, n):
    q, r = np.linalg.qr(rng.normal(size=(n, n)))
    return q * np.sign(np.diag(r))


def test_pca_recovers_a_known_basis():
    rng = np.random.default_rng(0)
    rot = _random_rotation(rng, 6)
    sd = np.array([3.0, 2.0, 1.2, 0.6, 0.3, 0.1])
    h = 0.4 + (rng.normal(size=(20000, 6)) * sd) @ rot.T
    mean, comps, var = pca(h)
    assert np.allclose(mean, 0.4, atol=0.06)
    assert np.allclose(np.abs(np.sum(comps * rot.T, axis=1)), 1.0, atol=2e-3)
    assert np.allclose(var, sd**2, rtol=0.05)
    assert np.allclose(comps @ comps.T, np.eye(6))
    assert np.all(comps[np.arange(6), np.argmax(np.abs(comps), axis=1)] > 0)  # sign rule


def test_mode_origin_is_the_most_frequent_value_per_joint():
    rng = np.random.default_rng(1)
    spread = rng.uniform(-1.0, 1.0, (3000, 3))
    spike = np.tile([0.3, -0.5, 0.0], (600, 1)) + rng.normal(0, 0.003, (600, 3))
    h = np.vstack([spread, spike])
    h[:, 2] = 0.25  # a constant joint (SAH middle abduction)
    mode = mode_origin(h)
    assert abs(mode[0] - 0.3) < np.deg2rad(2.0) and abs(mode[1] + 0.5) < np.deg2rad(2.0)
    assert mode[2] == 0.25
    assert abs(h.mean(axis=0)[0] - 0.3) > 0.1  # the mean is elsewhere


def test_box_holds_the_coverage_and_no_smaller_box_does():
    rng = np.random.default_rng(2)
    scores = rng.normal(size=(5000, 4)) * [2.0, 1.0, 0.5, 0.0]
    mu, sd, ks = box_multiples(scores, 0.9)
    assert ks[0] == pytest.approx(1.645, abs=0.06)  # a 1-D Gaussian's 90 % interval
    assert np.all(np.diff(ks) >= 0) and ks[3] == ks[2]  # a zero-variance PMD adds nothing
    for m in (1, 2, 3):
        inside = np.all(np.abs(scores[:, :m] - mu[:m]) <= ks[m - 1] * sd[:m], axis=1)
        smaller = np.all(np.abs(scores[:, :m] - mu[:m]) <= 0.98 * ks[m - 1] * sd[:m], axis=1)
        assert inside.mean() >= 0.9 > smaller.mean()


def test_group_box_holds_the_coverage_of_every_group_the_pooled_one_does_not():
    rng = np.random.default_rng(3)
    big = rng.normal(size=(4500, 2))
    small = rng.normal(size=(500, 2)) * [0.5, 1.0] + [2.5, 0.0]  # a rare group off to one side
    scores, groups = np.vstack([big, small]), np.repeat([1, 2], [4500, 500])

    def held(ks, mu, sd, m, g, scale=1.0):
        rows = scores[groups == g, :m]
        return np.all(np.abs(rows - mu[:m]) <= scale * ks[m - 1] * sd[:m], axis=1).mean()

    mu, sd, pooled = box_multiples(scores, 0.9)
    _, _, ks = box_multiples(scores, 0.9, groups)
    for m in (1, 2):
        assert held(pooled, mu, sd, m, 2) < 0.9  # the pooled box cuts the rare group
        assert min(held(ks, mu, sd, m, g) for g in (1, 2)) >= 0.9
        assert min(held(ks, mu, sd, m, g, 0.98) for g in (1, 2)) < 0.9  # and no smaller box
    assert np.array_equal(box_multiples(scores, 0.9, np.ones(len(scores)))[2], pooled)


def test_fit_box_rule_groups_is_recorded_and_widens_the_box(basis, session, sah_mapping,
                                                             tmp_path):
    samples = load_samples([session], sah_mapping.source_names)
    wide = fit_basis(sah_mapping, samples, box="groups")
    assert np.allclose(wide.components, basis.components) and np.all(wide.box_k >= basis.box_k)

    def worst_group(b):  # the smallest share of a Table I group inside the 3-PMD box
        q, (lo, hi) = b.project(b.samples, 3), b.box(3)
        inside = np.all((q >= lo - 1e-6) & (q <= hi + 1e-6), axis=1)
        return min(inside[b.sample_groups == g].mean() for g in np.unique(b.sample_groups))

    assert worst_group(wide) >= 0.9 > worst_group(basis)  # the pooled box cuts a group
    assert wide.extra == {"box_rule": "groups"} and "box_rule" not in basis.extra
    assert load_basis(wide.save(tmp_path / "wide")).extra["box_rule"] == "groups"
    with pytest.raises(SpecError, match="all or groups"):
        fit_basis(sah_mapping, samples, box="each")


def test_fit_clips_out_of_limit_joints_and_counts_them(basis, session, sah_mapping):
    samples = load_samples([session], sah_mapping.source_names)
    h = map_unclipped(sah_mapping, samples.human)
    lo, hi = independent_limits(sah_mapping)
    keep, out = in_limits(h, lo, hi)
    assert basis.sample_count == basis.samples_read == len(h) > keep.sum()
    assert np.allclose(basis.samples, np.clip(h, lo, hi), atol=1e-5)
    dropped = fit_basis(sah_mapping, samples, limits="drop")
    assert dropped.sample_count == keep.sum() and np.all(in_limits(dropped.samples, lo, hi)[0])
    with pytest.raises(SpecError, match="clip or drop"):
        fit_basis(sah_mapping, samples, limits="keep")
    assert basis.out_of_limits == dict(zip(basis.joint_names, out.sum(0).tolist(), strict=True))
    assert basis.out_of_limits["middle.abduction"] == 0 and basis.out_of_limits[
        "thumb.abduction"] > 0
    assert np.all(basis.samples >= lo - 1e-6) and np.all(basis.samples <= hi + 1e-6)
    assert basis.joint_names == sah_mapping.target_names and basis.dim == 13
    assert basis.variances[-1] < 1e-20  # middle abduction fixed at 0: one PMD carries nothing
    assert basis.origin[basis.joint_names.index("middle.abduction")] == 0.0
    assert set(np.unique(basis.sample_groups)) == set(range(1, 18))
    assert basis.hist_counts.sum(axis=1).tolist() == [len(h)] * 13
    assert basis.protocol == {"alpha": 0.8, "N": 3**13, "scale": 4e-5, "thin_deg": 3.0}
    assert len(basis.source_hash) == 64 and len(basis.sources) == 17


def test_projection_round_trip(basis):
    h = basis.samples[:50].astype(float)
    assert np.allclose(basis.reconstruct(basis.project(h, 13)), h, atol=1e-9)
    q = np.random.default_rng(3).normal(size=(10, 3)) * 0.1
    assert np.allclose(basis.project(basis.reconstruct(q), 3), q, atol=1e-12)
    proj = basis.projector(3, clip_to_limits=True)
    assert np.allclose(basis.projector(3)(h[0]), basis.reconstruct(basis.project(h[0], 3)))
    lo, hi = basis.lower, basis.upper
    expect = np.clip(basis.reconstruct(basis.project(h[0], 3)), lo, hi)
    assert np.allclose(proj(h[0]), expect)
    boxed = basis.projector(3, clip_to_box=True)
    blo, bhi = basis.box(3)
    far = basis.reconstruct(bhi + 1.0)
    assert np.allclose(boxed.coordinates(far), bhi)
    # the 90 % box of the fitted data holds 90 % of it
    qs = basis.project(basis.samples.astype(float), 3)
    assert np.mean(np.all((qs >= blo - 1e-6) & (qs <= bhi + 1e-6), axis=1)) >= 0.9  # float32


def test_fit_is_deterministic_and_mean_origin_is_an_option(session, sah_mapping, basis):
    again = fit_basis(sah_mapping, load_samples([session], sah_mapping.source_names))
    assert np.array_equal(again.components, basis.components)
    assert np.array_equal(again.origin, basis.origin)
    mean = fit_basis(sah_mapping, load_samples([session], sah_mapping.source_names), "mean")
    assert np.allclose(mean.origin, mean.mean) and np.allclose(mean.components,
                                                               basis.components)


def test_save_load_round_trip_and_no_overwrite(basis, tmp_path):
    basis.save(tmp_path / "b")
    got = load_basis(tmp_path / "b")
    for key in ("origin", "components", "variances", "box_k", "score_std"):
        assert np.allclose(getattr(got, key), getattr(basis, key))
    assert got.joint_names == basis.joint_names and got.out_of_limits == basis.out_of_limits
    assert np.array_equal(got.sample_groups, basis.sample_groups)
    with pytest.raises(SpecError, match="--force"):
        basis.save(tmp_path / "b")
    basis.save(tmp_path / "b", force=True)
    manifest = json.loads((tmp_path / "b" / "manifest.json").read_text())
    assert manifest["hand"] == "sah" and len(manifest["components"]) == 13
    assert manifest["source_hash"] == basis.source_hash


def _tamper(folder, manifest=None, arrays=None):
    m = json.loads((folder / "manifest.json").read_text())
    m.update(manifest or {})
    (folder / "manifest.json").write_text(json.dumps(m))
    if arrays:
        with np.load(folder / "basis.npz") as data:
            a = {k: data[k] for k in data.files}
        a.update(arrays)
        np.savez(folder / "basis.npz", **a)


@pytest.mark.parametrize("manifest,arrays,field", [
    ({"format": "other 1"}, None, "format"),
    ({"joint_names": ["a", "a"]}, None, "joint_names"),
    ({"origin_kind": "median"}, None, "origin_kind"),
    ({"sample_count": "many"}, None, "sample_count"),
    ({"coverage": 1.5}, None, "coverage"),
    (None, {"origin": np.zeros(12)}, "origin"),
    (None, {"components": np.ones((13, 13))}, "components"),
    (None, {"variances": np.arange(13.0)}, "variances"),
    (None, {"box_k": np.full(13, np.nan)}, "box_k"),
])
def test_bad_basis_files_name_the_file_and_field(basis, tmp_path, manifest, arrays, field):
    folder = basis.save(tmp_path / "bad")
    _tamper(folder, manifest, arrays)
    with pytest.raises(SpecError, match=field) as err:
        load_basis(folder)
    assert str(folder) in str(err.value)


def test_missing_or_broken_files(tmp_path):
    with pytest.raises(SpecError, match="manifest.json"):
        load_basis(tmp_path)
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(SpecError, match="line 1"):
        load_basis(tmp_path)
    with pytest.raises(RecordingError, match="no such session"):
        load_samples([tmp_path / "nope"], ("thumb.rotation",))


def test_raw_recordings_without_calibration_are_an_error(session, tmp_path, sah_mapping):
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "group_04.csv").write_bytes((session / "p01" / "group_04.csv").read_bytes())
    with pytest.raises(RecordingError, match="calibration"):
        load_samples([tmp_path / "s"], sah_mapping.source_names)
    got = load_samples([tmp_path / "s"], sah_mapping.source_names,
                       calibration=session / "p01" / "calibration.yaml")
    assert set(got.groups) == {4}


def test_any_hand_with_a_mapping(session):
    for name, dof in (("bh3", 9), ("human", 22)):
        mapping = compile_mapping(load_hand(name))
        b = fit_basis(mapping, load_samples([session], mapping.source_names))
        assert b.hand == name and b.dim == dof and 0 < b.sample_count <= b.samples_read
        assert np.allclose(b.components @ b.components.T, np.eye(dof))


def test_line_angle_is_between_undirected_lines():
    assert line_angle_deg(np.array([1, 0, 0]), np.array([-1, 0, 0])) == 0.0
    assert line_angle_deg(np.array([1, 0, 0]), np.array([0, 2, 0])) == pytest.approx(90.0)
    assert line_angle_deg(np.array([1, 1, 0]), np.array([-1, 0, 0])) == pytest.approx(45.0)
