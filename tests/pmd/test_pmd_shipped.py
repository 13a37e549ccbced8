"""Contract tests over the shipped PMD session and the shipped SAH basis."""

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.glove.recording_io import read_recording
from graspsim.hands import load_hand
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.basis import load_basis
from graspsim.pmd.fit import fit_basis, load_samples
from graspsim.pmd.protocol import JOINT_GROUPS, SESSION_PARAMS, group_sizes
from graspsim.pmd.synthetic import write_pmd_session

SESSION = data_dir("recordings") / "pmd"
BASIS = data_dir("models") / "sah" / "pmd"


@pytest.mark.skipif(not SESSION.is_dir(), reason="no shipped PMD session")
def test_shipped_session_is_reproduced_by_its_command(tmp_path):
    info = write_pmd_session(tmp_path)
    assert info["files"] == 17 * 3
    for f in sorted(SESSION.rglob("*.*")):
        assert f.read_bytes() == (tmp_path / f.relative_to(SESSION)).read_bytes(), f
    sizes = group_sizes(SESSION_PARAMS)
    for g in JOINT_GROUPS:
        rec = read_recording(SESSION / "p02" / f"group_{g.id:02d}.csv")
        assert rec.meta["pmd_group"] == g.id and len(rec) == sizes[g.id]


@pytest.mark.skipif(not BASIS.is_dir(), reason="no shipped basis")
def test_shipped_basis_is_the_fit_of_the_shipped_session():
    basis = load_basis(BASIS)
    mapping = compile_mapping(load_hand("sah"))
    assert basis.hand == "sah" and basis.joint_names == mapping.target_names
    samples = load_samples([SESSION], mapping.source_names)
    assert basis.source_hash == samples.source_hash
    again = fit_basis(mapping, samples)
    assert np.allclose(again.components, basis.components, atol=1e-9)
    assert np.allclose(again.origin, basis.origin) and again.sample_count == basis.sample_count


def _table_iv_and_thumb_reach(basis):
    from graspsim.pmd.analysis import SEED, finger_lines, line_angles

    angles = line_angles(finger_lines(basis))
    lo, hi = basis.box(3)
    grid = np.stack(np.meshgrid(*[np.linspace(a, b, 9) for a, b in zip(lo, hi, strict=True)]),
                    -1).reshape(-1, 3)
    h = np.clip(basis.reconstruct(grid), basis.lower, basis.upper)
    roll = h[:, basis.joint_names.index("thumb.roll")]
    return {k: abs(v - SEED["angles"][k]) for k, v in angles.items()}, roll.max() - roll.min()


@pytest.mark.skipif(not BASIS.is_dir(), reason="no shipped basis")
def test_shipped_basis_reproduces_table_iv_and_keeps_the_thumb_roll():
    off, roll_span = _table_iv_and_thumb_reach(load_basis(BASIS))
    assert max(off.values()) < 10, off  # every finger-line angle within 10° of seed 000's
    assert roll_span > 1.1  # the 90 % box of 3 PMDs swings the thumb into opposition


def test_a_fresh_generated_session_reproduces_table_iv(tmp_path):
    write_pmd_session(tmp_path, n_subjects=2, seed=404)
    mapping = compile_mapping(load_hand("sah"))
    basis = fit_basis(mapping, load_samples([tmp_path], mapping.source_names))
    off, roll_span = _table_iv_and_thumb_reach(basis)
    assert max(off.values()) < 10, off
    assert roll_span > 1.0
    assert 0.65 < basis.variances[:3].sum() / basis.variances.sum() < 0.85  # seed: 70.54 %


HUMAN_BASIS = data_dir("models") / "human" / "pmd_glove"


@pytest.mark.skipif(not HUMAN_BASIS.is_dir(), reason="no shipped human basis")
def test_human_basis_is_the_fit_of_its_documented_session(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the README's commands run in a scratch folder
    write_pmd_session("human_pmd_session", seed=2121)
    mapping = compile_mapping(load_hand("human"))
    samples = load_samples([tmp_path / "human_pmd_session"], mapping.source_names)
    shipped = load_basis(HUMAN_BASIS)
    assert shipped.source_hash == samples.source_hash and shipped.hand == "human"
    again = fit_basis(mapping, samples)
    assert np.allclose(again.components, shipped.components, atol=1e-9)
    assert np.allclose(again.box_k, shipped.box_k) and again.sample_count == shipped.sample_count
