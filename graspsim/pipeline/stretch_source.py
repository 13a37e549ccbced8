"""A pipeline source for the stretch-sensing glove (seed 001): replay, serial or emulated
strain signals turned into 22-joint human postures by the estimator of ``graspsim.estimate``."""

from __future__ import annotations

import itertools
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError, RecordingError
from graspsim.estimate.stretch_stream import StretchAngleStream, to_human_angles  # noqa: F401
from graspsim.glove.background import BackgroundReader
from graspsim.pipeline.sources import SessionSource, _timed, _until_stall
from graspsim.types import CYBERGLOVE22_CHANNELS, STRETCH9_CHANNELS, GloveFrame  # noqa: F401


def _estimator(seed: int = 1, n: int = 13, observation: str = "counts"):
    import warnings

    from graspsim.estimate.personal import StretchEstimator, synthetic_population

    warnings.filterwarnings("ignore", module="sklearn")
    _, pop = synthetic_population(n, np.random.default_rng(seed))
    return StretchEstimator(observation).fit(pop)


def _say(text: str) -> None:
    """One line on stderr: which observation the stretch stream runs on, and why."""
    print(f"stretch glove: {text}", file=sys.stderr, flush=True)


def open_stretch_source(spec: str, subject: str | None = None, baud: int = 115200,
                        seed: int = 0, seconds: float | None = None, speed: float = 1.0):
    """A pipeline source for the stretch glove: ``replay:FILE``, ``serial:PORT``, ``emulate``."""
    kind, _, arg = spec.partition(":")
    if kind not in ("replay", "serial", "emulate"):
        raise GraspSimError(f"--glove stretch --source {spec!r}: expected replay:FILE, "
                            "serial:PORT or emulate")
    group, personal = None, None
    if subject:
        from graspsim.estimate.personal import load_subject, subject_observation

        data = load_subject(subject)
        group = data.get("group")
        if group not in ("small", "large"):
            raise GraspSimError(f"{subject}: group: expected small or large, got {group!r}")
        personal = subject_observation(data)
    if personal is not None:
        cal = personal["calibration"]
        estimator = _estimator(cal["seed"], cal["population"], "personal")
        _say(f"personal observation (the wearer's gain per trace from {subject}; "
             f"calibration population {cal['population']}, seed {cal['seed']})")
    elif subject:
        estimator = _estimator()
        _say(f"counts observation ({subject} carries no gain: written by an older "
             "`glove personalise`; run it again for the personal observation)")
    elif kind == "emulate":  # the emulated wearer is personalised from its own session below
        estimator = _estimator(observation="personal")
    else:
        raise GraspSimError("--glove stretch: name the wearer's --subject file (from "
                            "`graspsim glove personalise`) for its hand-size group")
    closers = []
    labels = None
    if kind == "replay":
        from graspsim.glove.recording_io import read_recording
        from graspsim.glove.source import RecordingSource

        rec = read_recording(arg)
        if rec.channels != STRETCH9_CHANNELS or rec.units != "raw":
            raise RecordingError(f"{arg}: expected a raw stretch9 recording")
        frames: Iterator[GloveFrame] = iter(RecordingSource(rec))
        name = str(Path(arg))
    elif kind == "serial":
        from graspsim.glove.stretch_serial import StretchSerialGlove

        if not arg:
            raise GraspSimError("--source serial:PORT needs a port")
        reader = BackgroundReader(StretchSerialGlove(arg, baud=baud).open()).start()
        frames = _timed(iter(reader), seconds)
        closers.append(reader.close)
        name = f"serial:{arg}"
    else:
        from graspsim.glove import stretch_synthetic as ss
        from graspsim.glove.stretch_emulator import StretchGloveEmulator
        from graspsim.glove.stretch_serial import StretchSerialGlove

        rng = np.random.default_rng(seed)
        wearer = ss.make_stretch_subject("emulated", rng)
        if group is None:
            session, _ = ss.session_with_truth(wearer, rng, cycles=1, free_s=0)
            res = estimator.personalise(session)
            group = res["group"]
            personal = {"gain": res["gain"], "rest_counts": res["rest_counts"],
                        "hand_length_mm": res["hand_length_mm"]}
            _say("personal observation (the emulated wearer personalised from its own "
                 "synthetic session)")
        # the wearer holds the hand flat for 1 s, then performs each grasp type once
        grasps, grasp_labels = ss.grasp_motion(rng)
        jitter = rng.normal(0.0, ss.ANCHOR_STD, 9)
        still = np.deg2rad(0.4) * rng.standard_normal((60, ss.N_JOINTS))
        values = np.vstack([ss.sensor_counts(wearer, still, rng, jitter),
                            ss.sensor_counts(wearer, grasps, rng, jitter)])
        truth = ("rest",) * len(still) + grasp_labels
        emulator = StretchGloveEmulator(values, rate_hz=60.0 * speed, rng=rng).start()
        reader = BackgroundReader(StretchSerialGlove(emulator.port, baud=baud).open()).start()
        frames = itertools.islice(_until_stall(reader), len(values) - 2)
        if seconds is not None:
            frames = _timed(frames, seconds)
        closers += [reader.close, emulator.stop]
        name = f"emulate:{emulator.port}"
        labels = truth[:len(values) - 2]
    if group is None:
        raise GraspSimError("--glove stretch: name the wearer's --subject file (from "
                            "`graspsim glove personalise`) for its hand-size group")
    stream = StretchAngleStream(estimator, group, personal=personal)
    return SessionSource(name, stream(frames), CYBERGLOVE22_CHANNELS, 60.0, "rad", None, False,
                         closers=closers, labels=labels)
