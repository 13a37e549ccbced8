"""PMD analysis (lines, angles, capture, reconstruction) on known answers, and the report."""

import numpy as np
import pytest

from graspsim.errors import SpecError
from graspsim.hands import load_hand
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.analysis import (
    finger_capture,
    finger_lines,
    line_angles,
    pmd_loadings,
    reconstruction_errors,
)
from graspsim.pmd.basis import PmdBasis
from graspsim.pmd.fit import fit_basis, load_samples
from graspsim.pmd.protocol import TABLE_II_JOINTS, ProtocolParams
from graspsim.pmd.report import FIGURES, write_report
from graspsim.pmd.synthetic import write_pmd_session

J = len(TABLE_II_JOINTS)


def _unit(*names):
    v = np.zeros(J)
    v[[TABLE_II_JOINTS.index(n) for n in names]] = 1.0
    return v / np.linalg.norm(v)


def _known_basis():
    """PMD 1 = thumb flexion, PMD 2 = index + middle flexion together, PMD 3 = ring."""
    rows = [_unit("thumb.inner", "thumb.outer"),
            _unit("index.inner", "index.outer", "middle.inner", "middle.outer"),
            _unit("ring.inner", "ring.outer")]
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(np.column_stack([*rows, rng.normal(size=(J, J - 3))]))
    comps = q.T * np.sign(np.diag(q.T @ np.column_stack([*rows, q[:, 3:]])))[:, None]
    samples, groups = [], []
    for gid, names in ((3, ("thumb.inner", "thumb.outer")), (4, ("index.inner", "index.outer")),
                       (5, ("middle.inner", "middle.outer")), (6, ("ring.inner", "ring.outer"))):
        t = rng.uniform(0, 1, (50, 1))
        samples.append(0.1 + t * _unit(*names))
        groups += [gid] * 50
    h = np.vstack(samples)
    zeros = np.zeros(J)
    return PmdBasis("sah", TABLE_II_JOINTS, np.full(J, 0.1), h.mean(0), comps,
                    np.linspace(1, 0, J), zeros, np.ones(J), np.ones(J),
                    samples=h, sample_groups=np.array(groups))


def test_finger_lines_and_angles_on_a_known_basis():
    basis = _known_basis()
    assert np.allclose(basis.components @ basis.components.T, np.eye(J))
    lines = finger_lines(basis)
    assert set(lines) == {"thumb", "index", "middle", "ring"}
    assert np.allclose(np.abs(lines["thumb"].direction), [1, 0, 0], atol=1e-9)
    assert np.allclose(np.abs(lines["index"].direction), [0, 1, 0], atol=1e-9)
    assert all(ln.straightness == pytest.approx(1.0) for ln in lines.values())
    angles = line_angles(lines)
    assert angles[("index", "middle")] == pytest.approx(0.0, abs=1e-6)
    assert angles[("thumb", "index")] == pytest.approx(90.0)
    assert angles[("middle", "ring")] == pytest.approx(90.0)
    capture = finger_capture(basis)
    assert capture["thumb"] == pytest.approx(1.0) and capture["ring"] == pytest.approx(1.0)
    assert capture["index"] == pytest.approx(0.5)  # only index + middle is in the space
    assert pmd_loadings(basis, 1).startswith("thumb.")


def test_reconstruction_error_falls_to_zero_with_all_pmds():
    basis = _known_basis()
    rng = np.random.default_rng(1)
    h = 0.1 + rng.normal(size=(200, J)) * 0.2
    err = reconstruction_errors(basis, h)
    assert err.shape == (J,) and err[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(err) <= 1e-12)
    with pytest.raises(SpecError, match="joints"):
        reconstruction_errors(basis, h[:, :5])


@pytest.fixture(scope="module")
def small_basis(tmp_path_factory):
    out = tmp_path_factory.mktemp("pmd_rep")
    write_pmd_session(out, 1, 3, ProtocolParams(scale=4e-5))
    mapping = compile_mapping(load_hand("sah"))
    return fit_basis(mapping, load_samples([out], mapping.source_names))


def test_report_writes_figures_and_the_seed_table(small_basis, tmp_path):
    from graspsim.pmd.report import default_heldout

    heldout = default_heldout()[:2]
    info = write_report(small_basis, tmp_path / "r", heldout=heldout)
    assert len(info["figures"]) == len(FIGURES)
    for f in info["figures"]:
        data = open(f, "rb").read()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    md = (tmp_path / "r" / "report.md").read_text()
    assert "| variance in 3 PMDs | 70.54 % |" in md and "index – middle | 5.81 |" in md
    assert f"{100 * small_basis.explained()[:3].sum():.2f} %" in md
    assert "Differences from seed 000" in md
    rec = info["reconstruction_rms_deg"]
    assert len(rec) == 13 and rec[-1] == pytest.approx(0.0, abs=1e-6) and rec[0] > rec[5]
    with pytest.raises(SpecError, match="--force"):
        write_report(small_basis, tmp_path / "r", heldout=heldout)


def test_cli_report_of_missing_basis_is_one_line_error(tmp_path, capsys):
    from graspsim.cli import main

    assert main(["pmd", "report", str(tmp_path / "none"), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "manifest.json" in err


def test_cli_fit_prints_json_only_and_refuses_to_overwrite(tmp_path, capsys):
    import json

    from graspsim.cli import main

    write_pmd_session(tmp_path / "s", 1, 4, ProtocolParams(scale=3e-5))
    argv = ["pmd", "fit", str(tmp_path / "s"), "--hand", "bh3", "-o", str(tmp_path / "b"),
            "--json"]
    assert main(argv) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["hand"] == "bh3" and 0 < info["explained_3"] <= 1
    assert set(info["out_of_limits"]) == set(load_hand("bh3").independent_joints)
    assert main(argv) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["pmd", "fit", str(tmp_path / "nope"), "-o", str(tmp_path / "c")]) == 2
    assert "no such session" in capsys.readouterr().err
