"""The third-party generator's real-data effects: each one does what it says, and off is off."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from graspsim.glove.synthetic import CHANNELS, make_subject
from graspsim.glove.thirdparty import (
    EFFECT_NAMES,
    Effects,
    _crosstalk,
    _grasp_angles,
    _to_counts,
    write_thirdparty_set,
)

ALWAYS = 1 / 0.3 + 1e-9  # an effect strength at which every grasp file gets it


def test_without_and_off():
    assert set(EFFECT_NAMES) == {"noise", "drift", "crosstalk", "slow", "partial", "session"}
    assert Effects().without("drift").drift == 0.0 and Effects().without("drift").noise == 1.0
    assert all(getattr(Effects.off(), n) == 0.0 for n in EFFECT_NAMES)
    with pytest.raises(ValueError, match="unknown effect"):
        Effects().without("gravity")


def test_crosstalk_reaches_the_two_neighbours_only():
    rng = np.random.default_rng(0)
    impulse = np.zeros((1, len(CHANNELS)))
    impulse[0, 5] = 10.0
    out = _crosstalk(impulse, 1.0, rng)[0]
    assert out[5] == 10.0
    assert 0.4 < out[4] < 1.3 and 0.4 < out[6] < 1.3  # 10-25 % shared by two neighbours
    assert np.count_nonzero(out) == 3
    assert _crosstalk(impulse, 0.0, rng) is impulse


def _counts(effects, seed=1, n=400):
    rng = np.random.default_rng(seed)
    angles = np.full((n, len(CHANNELS)), 30.0)
    order = np.arange(len(CHANNELS))
    return _to_counts(angles, order, np.full(len(CHANNELS), 5.0), np.full(len(CHANNELS), 200.0),
                      np.full(n, 500.0), rng, effects)


def test_noise_and_drift_change_a_still_signal():
    clean = _counts(Effects.off())
    noisy = _counts(replace(Effects.off(), noise=1.0))
    drifting = _counts(replace(Effects.off(), drift=1.0))
    step = lambda c: np.median(np.abs(np.diff(c[:, :22], axis=0)))  # noqa: E731
    assert step(noisy) > 2 * step(clean)
    creep = lambda c: np.abs(c[-50:, :22].mean(0) - c[:50, :22].mean(0)).mean()  # noqa: E731
    assert creep(drifting) > 5 * creep(clean)


def test_slow_grasps_last_longer_and_partial_holds_are_short_and_less_closed():
    subject = make_subject("p01", np.random.default_rng(2))
    lengths = {}
    extent = {}
    for name, fx in (("off", Effects.off()), ("slow", Effects(slow=ALWAYS, partial=0)),
                     ("partial", Effects(slow=0, partial=ALWAYS))):
        rng = np.random.default_rng(3)
        files = [_grasp_angles(subject, "power", rng, "full", fx) for _ in range(12)]
        lengths[name] = np.mean([len(a) for a in files])
        extent[name] = np.mean([np.abs(a - a[:20].mean(0)).max(axis=0).mean() for a in files])
    assert lengths["slow"] > lengths["off"] + 60  # the close takes 3-5 times longer
    assert lengths["partial"] < lengths["off"] - 60  # 0.25-0.5 s holds instead of 1.2-2 s
    assert extent["partial"] < extent["off"]


def test_sessions_and_drift_move_the_rest_posture_between_files(tmp_path):
    spread = {}
    for name, fx in (("off", Effects.off()), ("on", Effects(noise=0, crosstalk=0, slow=0,
                                                            partial=0))):
        tp = write_thirdparty_set(tmp_path / name, np.random.default_rng(4), n_subjects=1,
                                  per_class_per_subject=6, classes=("rest",), effects=fx,
                                  sessions=3)
        means = []
        for f in sorted((tp.root / "rest").glob("*.txt")):
            rows = np.loadtxt(f, delimiter=",", skiprows=1)
            means.append(rows[:, 2:24].mean(axis=0))
        spread[name] = float(np.std(means, axis=0).mean())
    assert spread["on"] > 2 * spread["off"]
