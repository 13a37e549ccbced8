"""The glove-to-grasp pipeline end to end: replay, emulated glove on a pty, bad sources."""

import json

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.classify.store import load_model
from graspsim.cli import main
from graspsim.pipeline import Session, SessionConfig
from graspsim.pipeline.runner import run_sources
from graspsim.pipeline.sources import emulate_source, replay_source

RECORDINGS = data_dir("recordings") / "synthetic"


@pytest.fixture(scope="module")
def model():
    return load_model("default")


def test_replay_recognises_and_tests_the_grasp(model):
    src = replay_source(RECORDINGS / "s02" / "cylindrical_03.csv")
    with Session(SessionConfig(hands=("bh3",)), model) as session:
        events = session.run_source(src)
        # every frame drove the hand: its world's joints moved toward the mapped targets
        moved = session.drivers["bh3"].joint_positions()
    assert len(events) == 1
    event = events[0]
    assert event.true_label == "cylindrical"
    assert event.prediction.label == "cylindrical"
    (outcome,) = event.outcomes
    assert outcome.object == src.object
    assert outcome.result is not None and outcome.result.grasp_type == "cylindrical"
    assert outcome.result.steps > 100
    assert np.abs(moved).max() > 0.1


def test_emulated_glove_over_a_pty_end_to_end(model, tmp_path):
    src = emulate_source(seed=3, rate_hz=100.0, speed=4.0)  # 100 Hz data, streamed 4x fast
    assert src.name.startswith("emulate:/dev/")
    rrd = tmp_path / "run.rrd"
    report = run_sources([src], SessionConfig(hands=("bh3",)), "default", rrd=rrd,
                         progress=False)
    # one synthetic subject performs each of the five types once
    assert len(report.events) >= 4
    assert report.frames > 500
    recognised = [e.prediction.label for e in report.events]
    assert len(set(recognised)) >= 3
    # the emulator streams its per-frame truth: every grasp carries its true type
    assert all(e.true_label for e in report.events)
    assert report.recognition_accuracy() >= 0.8
    assert all(e.outcomes[0].result is not None for e in report.events if e.chosen != "unknown")
    from rerun.chunk import RrdReader

    texts, successes = [], []
    for chunk in RrdReader(rrd).stream().to_chunks():
        batch = chunk.to_record_batch()
        if chunk.entity_path == "/log":
            texts += [t for cell in batch.column("TextLog:text").to_pylist() if cell
                      for t in cell]
        elif chunk.entity_path == "/results/bh3/success":
            successes += [v for cell in batch.column("Scalars:scalars").to_pylist() if cell
                          for v in cell]
    assert any(t.startswith("stream: emulate:/dev/") for t in texts)
    for e in report.events:
        assert any(f"recognised {e.prediction.label}" in t for t in texts)
    ran = [e.success("bh3") for e in report.events if e.success("bh3") is not None]
    assert successes == [1.0 if ok else 0.0 for ok in ran]


def test_run_json_over_a_replay(capsys):
    path = RECORDINGS / "s03" / "power_02.csv"
    code = main(["run", "--source", f"replay:{path}", "--hands", "bh3", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["grasps"] == 1
    (row,) = out["rows"]
    assert row["true_type"] == "power" and row["hand"] == "bh3"
    assert row["success"] in (True, False)


@pytest.mark.parametrize("argv, needle", [
    (["run", "--source", "replay:/nope/missing.csv", "--hands", "bh3"], "no such recording"),
    (["run", "--source", "serial:/dev/does-not-exist", "--hands", "bh3",
      "--calibration", str(RECORDINGS / "s01" / "calibration.yaml")], "does-not-exist"),
    (["run", "--source", "replay:" + str(RECORDINGS / "s01" / "hook_01.csv"),
      "--hands", "nohand"], "unknown hand 'nohand'"),
    (["run", "--source", "tape:x"], "expected one of"),
])
def test_bad_sources_give_one_line_errors(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err
    assert len(err.splitlines()) == 1


def test_a_source_failing_half_way_keeps_what_was_produced(tmp_path):
    from graspsim.errors import GloveDisconnectedError
    from graspsim.pipeline.sources import SessionSource

    first = replay_source(RECORDINGS / "s05" / "hook_02.csv")
    second = replay_source(RECORDINGS / "s05" / "power_02.csv")

    on_disk = []  # what results.csv held at the moment of the failure, before any cleanup

    def frames():
        yield from first.frames
        for i, frame in enumerate(second.frames):
            if i == 60:  # mid-reach of the second grasp: the cable is pulled
                on_disk.append(results.read_text().splitlines())
                raise GloveDisconnectedError("emulated: cable pulled")
            yield frame

    results, rrd = tmp_path / "results.csv", tmp_path / "run.rrd"
    broken = SessionSource("flaky-glove", frames(), first.channels, first.rate_hz,
                           first.units, first.calibration, False)
    with pytest.raises(GloveDisconnectedError):
        run_sources([broken], SessionConfig(hands=("bh3",)), "default", rrd=rrd,
                    progress=False, results=results)
    rows = results.read_text().splitlines()
    assert len(rows) == 2 and ",hook," in rows[1]
    assert on_disk == [rows]  # the first grasp's row was flushed as it happened
    from rerun.chunk import RrdReader

    entities = {c.entity_path for c in RrdReader(rrd).stream().to_chunks()}
    assert "/results/bh3/success" in entities


def test_an_unknown_grasp_type_never_stops_the_session(model):
    from graspsim.types import GraspPrediction

    src = replay_source(RECORDINGS / "s06" / "cylindrical_04.csv")
    with Session(SessionConfig(hands=("bh3",), threshold=0.9), model) as session:
        session.begin(src.channels, src.rate_hz, src.calibration, src.units, src.label,
                      src.object, src.name)
        unsure = GraspPrediction("power", {"power": 0.5, "cylindrical": 0.5}, 0.0)
        event = session._grasp(unsure, np.zeros(22), 0.0)
        assert event.chosen == "unknown" and session.unknown == 1
        # the neutral pre-shape was used on the recording's object with its own grasp type
        (outcome,) = event.outcomes
        assert outcome.object == src.object and outcome.result is not None
        events = session.run(src.frames)  # and the stream goes on
    assert len(events) == 1 and events[0].chosen == "cylindrical"


def test_map_command_reports_fingertip_agreement_and_tunes(capsys, tmp_path):
    path = str(RECORDINGS / "s02" / "chuck_01.csv")
    assert main(["map", "--hand", "sah", path, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["frames"] > 100 and len(out["joints"]) == 17
    assert len(out["trajectory"]) == out["frames"] and len(out["trajectory"][0]) == 17
    assert 0.0 < out["mean_fingertip_distance_m"] < 0.2
    tuned = tmp_path / "tuned.yaml"
    assert main(["map", "tune", "--hand", "bh3", path, "-o", str(tuned), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["after_m"] < res["before_m"]
    import yaml

    from graspsim.hands import load_hand
    from graspsim.mapping.joints import compile_mapping

    section = yaml.safe_load(tuned.read_text())["mapping"]
    compile_mapping(load_hand("bh3"), section)  # the written section is a valid mapping


def test_physics_following_and_video(tmp_path):
    import cv2

    video = tmp_path / "run.mp4"
    src = replay_source(RECORDINGS / "s01" / "power_03.csv")
    config = SessionConfig(hands=("bh3",), follow="physics")
    report = run_sources([src], config, "default", video=video, progress=False)
    assert len(report.events) == 1
    assert (tmp_path / "run.rrd").stat().st_size > 10_000  # the rerun file goes beside it
    capture = cv2.VideoCapture(str(video))
    frames = 0
    while capture.read()[0]:
        frames += 1
    assert frames > 10


def test_physics_following_moves_the_hand_by_its_motors(model):
    src = replay_source(RECORDINGS / "s01" / "power_03.csv")
    with Session(SessionConfig(hands=("bh3",), follow="physics"), model) as session:
        driver = session.drivers["bh3"]
        steps_before = driver.world.steps
        session.run_source(src)
        assert driver.world.steps - steps_before >= session.frames  # stepped every frame
        lag = np.abs(driver.joint_positions() - driver.targets).max()
        driver.world.step(120)  # motors are velocity-limited: give them half a second
        settled = np.abs(driver.joint_positions() - driver.targets).max()
    assert settled < 0.05 and settled < lag


def test_a_non_grasp_class_runs_no_trial(model):
    src = replay_source(RECORDINGS / "s02" / "cylindrical_03.csv")
    with Session(SessionConfig(hands=("bh3",)), model) as session:
        session.begin(src.channels, src.rate_hz, src.calibration, src.units, src.label,
                      src.object, src.name)
        # the same classifier, with its "cylindrical" class named as a still hand ("rest")
        session.online._classes = ["rest" if c == "cylindrical" else c
                                   for c in session.online._classes]
        events = session.run(src.frames)
    assert events == [] and session.no_grasp == 1
