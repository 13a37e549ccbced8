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
