"""End to end over ptys: emulate a stretch glove playing a session -> record -> personalise ->
build the personal human hand -> run the pipeline from an emulated stretch glove on it."""

import numpy as np
import pytest
import yaml

from graspsim.cli import main
from graspsim.glove import stretch_synthetic as ss
from graspsim.glove.record import record
from graspsim.glove.recording_io import read_recording
from graspsim.glove.stretch_emulator import StretchGloveEmulator


def test_emulate_record_personalise_build(tmp_path, capsys):
    rng = np.random.default_rng(5)
    subject = ss.make_stretch_subject("wearer", rng)
    session, _ = ss.session_with_truth(subject, rng, donnings=3, cycles=1, free_s=0)
    # the live session starts with the glove off
    values = np.vstack([session.values[120:180], session.values])
    with StretchGloveEmulator(values, rate_hz=600) as emu:
        info = record(emu.port, str(tmp_path / "live.csv"), n_frames=len(values) - 5,
                      glove="stretch")
    assert info["frames"] == len(values) - 5 and info["dropped"] == 0
    assert info["parsed_frames"] >= info["frames"]
    rec = read_recording(tmp_path / "live.csv")
    assert len(rec) == info["frames"]
    assert rec.labels is None and rec.layout == "stretch9"
    out = tmp_path / "subject.yaml"
    assert main(["glove", "personalise", str(tmp_path / "live.csv"), "-o", str(out),
                 "--population", "6"]) == 0
    data = yaml.safe_load(out.read_text())
    assert data["format"] == "graspsim-subject 2" and data["observation"] == "personal"
    assert data["calibration"] == {"population": 6, "seed": 1}
    gain = np.array(list(data["gain"].values()))
    assert len(gain) == 9 and np.all((gain >= 0.7) & (gain <= 1.3)) and gain.std() > 0
    assert list(data["rest_counts"].values()) == pytest.approx(
        session.values[120:180].mean(axis=0), abs=30)  # the glove-off frames it began with
    est = np.array([data["bones_m"][b] for b in ss.BONES])
    assert np.abs(est - subject.bones).mean() < 0.004  # within 4 mm on average
    assert main(["hands", "build", "human", "--bones", str(out), "-o",
                 str(tmp_path / "me")]) == 0
    assert (tmp_path / "me" / "hand.urdf").is_file()
    text = (tmp_path / "me" / "hand.yaml").read_text()
    assert f"{data['bones_m']['index.pp']:.4f}"[:5] in text  # the personal proximal phalanx
    capsys.readouterr()

    from graspsim.classify.store import load_model
    from graspsim.pipeline import Session, SessionConfig
    from graspsim.pipeline.stretch_source import open_stretch_source

    src = open_stretch_source("emulate", subject=str(out), seed=2, speed=6.0)
    assert src.name.startswith("emulate:/dev/")
    assert "stretch glove: personal observation" in capsys.readouterr().err
    with Session(SessionConfig(hands=(str(tmp_path / "me"),)), load_model("default")) as s:
        (driver,) = s.drivers.values()
        moved = np.zeros(len(driver.hand.joint_names))  # the farthest each joint went
        follow = driver.follow

        def watched(human22):
            targets = follow(human22)
            np.maximum(moved, np.abs(driver.joint_positions()), out=moved)
            return targets

        driver.follow = watched
        events = s.run_source(src)
        frames, dropped = s.frames, s.dropped
    assert frames > 1000 and dropped == 0
    assert len(events) >= 3  # the wearer's grasps were found in the Kalman angles
    # the glove's grasps drove the personal hand (over the run: the stream may end at rest)
    assert moved.max() > 0.3


def test_personalise_rejects_a_cyberglove_recording(tmp_path, capsys):
    from graspsim.glove.recording_io import write_recording
    from graspsim.types import CYBERGLOVE22_CHANNELS, Recording

    rec = Recording(np.arange(300) / 60.0, np.full((300, 22), 100.0), CYBERGLOVE22_CHANNELS)
    write_recording(rec, tmp_path / "cg.csv")
    assert main(["glove", "personalise", str(tmp_path / "cg.csv"), "-o",
                 str(tmp_path / "x.yaml"), "--population", "5"]) == 2
    assert "stretch9" in capsys.readouterr().err


def test_bad_subject_file_names_the_field(tmp_path, capsys):
    bad = tmp_path / "subject.yaml"
    bones = {b: 0.03 for b in ss.BONES}
    bones["index.pp"] = 3.0  # millimetres typed as metres
    bad.write_text(yaml.safe_dump({"bones_m": bones, "alpha_abd_deg": 40,
                                   "gamma_roll_deg": -70}))
    assert main(["hands", "build", "human", "--bones", str(bad), "-o", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "subject.yaml" in err and "bones_m.index.pp" in err


def test_emulate_and_record_commands_in_separate_processes(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from graspsim.types import STRETCH9_CHANNELS

    cmd = [sys.executable, "-m", "graspsim", "glove"]
    emu = subprocess.Popen([*cmd, "emulate", "--glove", "stretch", "--rate", "600",
                            "--corrupt", "0.05", "--seed", "2"], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    try:
        port = emu.stdout.readline().strip()
        assert Path(port).exists(), port
        out = tmp_path / "s.csv"
        done = subprocess.run([*cmd, "record", "--glove", "stretch", "--port", port, "--frames",
                               "300", "-o", str(out), "--json"], capture_output=True, text=True,
                              timeout=60)
        assert done.returncode == 0, done.stderr
        rec = read_recording(out)
        assert len(rec) == 300 and rec.channels == STRETCH9_CHANNELS
        assert rec.values.min() > 3000  # synthetic counts sit above the ADC offset
    finally:
        emu.terminate()
        emu.wait(timeout=10)
    assert emu.returncode == 0 and "sent" in emu.stderr.read()


def test_an_old_subject_file_runs_on_the_counts_observation_and_says_so(tmp_path, capsys):
    """A format-1 file (no gain) replays through the counts observation, named on stderr."""
    from graspsim.glove.recording_io import write_recording
    from graspsim.pipeline.stretch_source import open_stretch_source
    from graspsim.types import STRETCH9_CHANNELS, Recording

    rng = np.random.default_rng(4)
    subject = ss.make_stretch_subject("old", rng)
    q = np.deg2rad(20.0) * np.abs(np.sin(np.linspace(0, 6, 400)))[:, None] * np.ones(10)
    counts = ss.sensor_counts(subject, np.vstack([np.zeros((60, 10)), q]), rng)
    write_recording(Recording(np.arange(len(counts)) / 60.0, counts, STRETCH9_CHANNELS, "raw",
                              "stretch9"), tmp_path / "r.csv")
    old = tmp_path / "old.yaml"
    old.write_text(yaml.safe_dump({"format": "graspsim-subject 1", "group": "large",
                                   "bones_m": {b: 0.03 for b in ss.BONES},
                                   "alpha_abd_deg": 40.0, "gamma_roll_deg": -70.0}))
    src = open_stretch_source(f"replay:{tmp_path / 'r.csv'}", subject=str(old))
    assert "stretch glove: counts observation" in capsys.readouterr().err
    frames = list(src.frames)
    assert len(frames) == 400 and np.isfinite([f.values for f in frames]).all()
