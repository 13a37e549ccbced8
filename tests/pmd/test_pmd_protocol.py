"""Seed 000's acquisition protocol: Table I, Eq. (1), thinning, the synthetic 17-group subject
and the guided session over an emulated glove on a pty."""

import math

import numpy as np
import pytest

from graspsim.errors import GraspSimError, UnknownNameError
from graspsim.glove.calibration import Calibration
from graspsim.glove.recording_io import read_recording
from graspsim.pmd.protocol import (
    JOINT_GROUPS,
    TABLE_II_JOINTS,
    ProtocolParams,
    Thinner,
    group,
    group_size,
    group_sizes,
    thin_mask,
)
from graspsim.pmd.record import emulated_session
from graspsim.pmd.synthetic import make_pmd_subject, synthesize_group, write_pmd_session


def test_table_one_has_17_groups_with_the_seeds_joint_counts():
    assert [g.id for g in JOINT_GROUPS] == list(range(1, 18))
    assert [g.n_joints for g in JOINT_GROUPS] == [3, 3, 4, 3, 3, 3, 7, 7, 7, 6, 6, 6, 10, 10,
                                                  10, 9, 13]
    assert group(17).joints == TABLE_II_JOINTS
    assert group(1).joints == ("thumb.abduction", "thumb.inner", "thumb.outer")
    assert group(2).joints == ("thumb.roll", "thumb.abduction", "thumb.inner")
    assert group(12).label == "index + ring" and group(12).fingers == ("index", "ring")
    assert [g.single_finger for g in JOINT_GROUPS[:6]] == [None, None, "thumb", "index",
                                                           "middle", "ring"]
    assert "middle_index.abduction" in group(4).glove_channels
    assert group(5).glove_channels == ("middle.mcp", "middle.pip", "middle.dip")
    with pytest.raises(UnknownNameError, match="joint group '18'"):
        group(18)


def test_eq1_group_sizes():
    n = 3**13
    assert group_size(13) == pytest.approx(n * math.exp(-0.8 / 13))
    assert group_size(3) == pytest.approx(1221137.166, abs=1e-3)  # 1594323 e^(-0.8/3)
    sizes = group_sizes()
    assert sizes[17] == round(n * math.exp(-0.8 / 13)) and sizes[1] == round(
        n * math.exp(-0.8 / 3))
    assert sizes[17] > sizes[13] > sizes[16] > sizes[7] > sizes[10] > sizes[3] > sizes[1]
    assert set(group_sizes(ProtocolParams(alpha=0.0)).values()) == {n}
    scaled = group_sizes(ProtocolParams(scale=2e-4))
    assert scaled[1] == 244 and scaled[17] == 300 and sum(scaled.values()) == 4644
    assert group_sizes(ProtocolParams(alpha=1.0, n=100))[4] == round(100 * math.exp(-1 / 3))


def test_bad_protocol_parameters_are_errors():
    with pytest.raises(GraspSimError, match="alpha"):
        ProtocolParams(alpha=-1)
    with pytest.raises(GraspSimError, match="scale"):
        ProtocolParams(scale=float("nan"))
    with pytest.raises(GraspSimError, match="scale \\* N"):
        ProtocolParams(scale=0.0)
    with pytest.raises(GraspSimError, match="at least one joint"):
        group_size(0)


def test_thinning_counts_a_frame_once_it_moved_past_the_threshold():
    v = np.array([[0, 0], [0.5, 0], [1.0, 0.2], [1.2, 0.1], [1.0, -0.9], [3, 3]], float)
    assert thin_mask(v, 1.0).tolist() == [True, False, True, False, True, True]
    assert thin_mask(v, 1.0, last=v[0]).tolist() == [False, False, True, False, True, True]
    th = Thinner(1.0)
    assert [th.accept(r) for r in v] == thin_mask(v, 1.0).tolist()
    assert (th.seen, th.kept) == (6, 4)


def test_synthetic_group_moves_its_joints_keeps_the_rest_still_and_is_thinned():
    params = ProtocolParams(scale=2e-4)
    rec = synthesize_group(make_pmd_subject("a", np.random.default_rng(3)), group(4), 200,
                           params, np.random.default_rng(4))
    assert len(rec) == 200 and rec.meta["pmd_group"] == 4 and rec.units == "raw"
    cal = make_pmd_subject("a", np.random.default_rng(3)).subject.sensor.true_calibration()
    deg = np.rad2deg(cal.apply(rec.values, rec.channels))
    # robust spread: the glove model has rare sensor dropouts (a reading of 1 for a few frames)
    spread = dict(zip(rec.channels, np.percentile(deg, 99, 0) - np.percentile(deg, 1, 0),
                      strict=True))
    assert spread["index.mcp"] > 40 and spread["index.pip"] > 40
    # the middle finger is dragged along by the index (seed 000: index and middle move as one)
    assert 0.5 * spread["index.mcp"] < spread["middle.mcp"] < spread["index.mcp"]
    still = [c for c in rec.channels if not c.startswith(("index", "middle"))
             and "abduction" not in c]
    assert max(spread[c] for c in still) < 12, spread
    step = np.abs(np.diff(deg, axis=0)).max(axis=1)
    assert step.min() >= params.thin_deg - 1e-9


def test_synthetic_session_is_deterministic(tmp_path):
    params = ProtocolParams(scale=2e-5)
    a = write_pmd_session(tmp_path / "a", 1, 5, params)
    b = write_pmd_session(tmp_path / "b", 1, 5, params)
    assert a == b and a["files"] == 17 and a["samples"] == sum(group_sizes(params).values())
    for f in sorted((tmp_path / "a" / "p01").iterdir()):
        assert f.read_bytes() == (tmp_path / "b" / "p01" / f.name).read_bytes()
    c = write_pmd_session(tmp_path / "c", 1, 6, params)
    assert (tmp_path / "c/p01/group_17.csv").read_bytes() != (
        tmp_path / "a/p01/group_17.csv").read_bytes() and c["samples"] == a["samples"]


def test_guided_session_over_emulated_glove_on_a_pty(tmp_path):
    params = ProtocolParams(scale=2e-5)
    groups = (group(4), group(10))
    info = emulated_session(tmp_path, params, groups, seed=2, speed=20, out=None)
    sizes = group_sizes(params)
    assert [r["samples"] for r in info["groups"]] == [sizes[4], sizes[10]]
    cal = Calibration.load(tmp_path / "calibration.yaml")
    for g in groups:
        rec = read_recording(tmp_path / f"group_{g.id:02d}.csv")
        assert rec.meta["pmd_group"] == g.id and rec.meta["pmd_target"] == sizes[g.id]
        assert float(rec.meta["pmd_alpha"]) == 0.8 and float(rec.meta["pmd_scale"]) == 2e-5
        assert len(rec) == sizes[g.id] and rec.values.min() >= 1 and rec.values.max() <= 254
        deg = np.rad2deg(cal.apply(rec.values, rec.channels))
        assert np.abs(np.diff(deg, axis=0)).max(axis=1).min() >= params.thin_deg - 1e-9
    with pytest.raises(GraspSimError, match="--force"):
        emulated_session(tmp_path, params, groups, seed=2, speed=20, out=None)


def test_cli_synth_refuses_to_overwrite(tmp_path, capsys):
    from graspsim.cli import main

    out = tmp_path / "s"
    assert main(["pmd", "synth", "-o", str(out), "--subjects", "1", "--scale", "1e-5"]) == 0
    assert len(list((out / "p01").glob("group_*.csv"))) == 17
    assert main(["pmd", "synth", "-o", str(out), "--subjects", "1", "--scale", "1e-5"]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["pmd", "record", "--source", "emulate", "-o", str(out), "--groups", "4,x"]) == 2
    assert "--groups" in capsys.readouterr().err


def test_guided_session_on_a_serial_port_with_calibration(tmp_path):
    from graspsim.glove.emulator import GloveEmulator
    from graspsim.pmd.record import serial_session
    from graspsim.pmd.synthetic import group_stream

    params = ProtocolParams(scale=2e-5)
    rng = np.random.default_rng(8)
    subject = make_pmd_subject("live", rng)
    cal_path = subject.subject.sensor.true_calibration().save(tmp_path / "user.yaml")
    values = np.vstack([group_stream(subject, group(g), 40, params, rng) for g in (3, 16)])
    with GloveEmulator(values, sensors=22, rate_hz=2000) as emu:
        info = serial_session(emu.port, tmp_path / "live", params, (group(3), group(16)),
                              calibration=str(cal_path), rate_hz=None, interactive=False,
                              out=None)
    sizes = group_sizes(params)
    assert [r["samples"] for r in info["groups"]] == [sizes[3], sizes[16]]
    assert (tmp_path / "live" / "calibration.yaml").read_bytes() == cal_path.read_bytes()
    rec = read_recording(tmp_path / "live" / "group_16.csv")
    assert rec.meta["pmd_group"] == 16 and rec.meta["port"] == emu.port and len(rec) == sizes[16]


def test_cli_record_over_emulated_glove(tmp_path, capsys):
    import json

    from graspsim.cli import main

    out = tmp_path / "e"
    assert main(["pmd", "record", "--source", "emulate", "-o", str(out), "--groups", "5",
                 "--scale", "2e-5", "--speed", "20", "--quiet", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["groups"][0]["group"] == 5 and (out / "group_05.csv").is_file()
    assert (out / "calibration.yaml").is_file()
