"""Teleoperation through the PMD space: --mapping pmd:M wraps the direct mapping."""

import shutil

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.errors import GraspSimError, SpecError
from graspsim.hands import load_hand
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.basis import load_basis
from graspsim.pmd.fit import load_samples
from graspsim.pmd.report import default_heldout
from graspsim.pmd.teleop import PmdMapping, mapping_for, parse_mapping_kind

BASIS = data_dir("models") / "sah" / "pmd"


@pytest.fixture(scope="module")
def human():
    mapping = compile_mapping(load_hand("sah"))
    return load_samples(default_heldout()[:3], mapping.source_names).human


def test_parse_mapping_kind():
    assert parse_mapping_kind("direct") == ("direct", None)
    assert parse_mapping_kind("pmd:3") == ("pmd", 3)
    for bad in ("pmd", "pmd:0", "pmd:x", "eigen:3"):
        with pytest.raises(GraspSimError, match="--mapping"):
            parse_mapping_kind(bad)


def test_pmd_mapping_projects_into_the_box(human):
    sah = load_hand("sah")
    m = mapping_for(sah, "pmd:3")
    assert isinstance(m, PmdMapping) and m.hand is sah and m.fingers
    basis = load_basis(BASIS)
    lo, hi = basis.box(3)
    q = m.coordinates(human)
    assert q.shape == (len(human), 3) and np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    batch = m.independent(human)
    for i in (0, 50, len(human) - 1):  # one frame at a time == the batch
        assert np.allclose(m.independent(human[i]), batch[i])
        assert np.allclose(m.last_coordinates, q[i])
    direct = compile_mapping(sah).independent(human)
    inside = np.all((basis.project(direct, 3) >= lo) & (basis.project(direct, 3) <= hi), axis=1)
    assert np.allclose(batch[inside], np.clip(basis.reconstruct(basis.project(direct[inside], 3)),
                                              basis.lower, basis.upper))
    assert m.full(human[0]).shape == (len(sah.joint_names),)
    assert m.targets(human[0]).names == sah.joint_names


def test_postures_beyond_the_recorded_range_land_inside_the_box_on_both_sides(human):
    """A hand more flexible than the recorded ones (each joint at the recorded minimum or
    maximum, widened by 0.5 rad): its pmd:3 coordinates leave the 90 % box below and above,
    and are clipped back on both sides, the same whether the frames come one at a time or
    as a batch."""
    sah = load_hand("sah")
    m = mapping_for(sah, "pmd:3")
    basis = load_basis(BASIS)
    lo, hi = basis.box(3)
    rng = np.random.default_rng(0)
    wide = np.where(rng.random((400, human.shape[1])) < 0.5, human.min(0) - 0.5,
                    human.max(0) + 0.5)
    raw = basis.project(compile_mapping(sah).independent(wide), 3)
    assert (raw < lo).any() and (raw > hi).any()  # the case this test is about
    q = m.coordinates(wide)
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    inside = np.all((raw >= lo) & (raw <= hi), axis=1)
    assert np.allclose(q[inside], raw[inside])  # what lies in the box is not moved
    for i in np.flatnonzero(~inside)[:10]:
        assert np.allclose(m.independent(wide[i]), m.independent(wide)[i])


def test_all_pmds_without_the_box_is_the_direct_mapping(human):
    direct = compile_mapping(load_hand("sah"))
    full = PmdMapping(direct, load_basis(BASIS), 13, box=False)
    assert np.allclose(full.independent(human), direct.independent(human), atol=1e-9)
    with pytest.raises(GraspSimError, match="1..13"):
        PmdMapping(direct, load_basis(BASIS), 14)


def test_human_hand_stays_direct_and_a_hand_without_basis_is_an_error(tmp_path):
    assert not isinstance(mapping_for(load_hand("human"), "pmd:3"), PmdMapping)
    folder = tmp_path / "sah_copy"
    folder.mkdir()
    shutil.copy(data_dir("models") / "sah" / "hand.yaml", folder / "hand.yaml")
    with pytest.raises(SpecError, match="no PMD basis") as err:
        mapping_for(load_hand(folder), "pmd:3")
    assert str(folder / "pmd" / "manifest.json") in str(err.value)
    with pytest.raises(SpecError, match="does not fit"):
        PmdMapping(compile_mapping(load_hand("bh3")), load_basis(BASIS), 3)


def test_session_logs_pmd_coordinates(tmp_path):
    from rerun.chunk import RrdReader

    from graspsim.pipeline import SessionConfig
    from graspsim.pipeline.runner import run_sources
    from graspsim.pipeline.sources import replay_source

    with pytest.raises(GraspSimError, match="--mapping"):
        SessionConfig(mapping="pmd")
    src = replay_source(data_dir("recordings") / "synthetic" / "s02" / "hook_03.csv")
    rrd = tmp_path / "run.rrd"
    report = run_sources([src], SessionConfig(hands=("sah",), mapping="pmd:3"), "default",
                         rrd=rrd, progress=False)
    assert report.frames > 100
    entities = {c.entity_path for c in RrdReader(rrd).stream().to_chunks()}
    assert {"/joints/sah_pmd/pmd1", "/joints/sah_pmd/pmd3"} <= entities, sorted(entities)[:20]
