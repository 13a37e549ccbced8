"""Small synthetic grasp recordings for the classify tests (written to disk, read back)."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.types import CYBERGLOVE22_CHANNELS, Recording

RATE = 100.0
CLASSES = ("alpha", "beta", "gamma")


def class_postures(rng: np.random.Generator, n_classes: int = 3) -> np.ndarray:
    """Hold postures (radians over the 22 channels) of well-apart classes."""
    base = rng.uniform(0.2, 1.2, size=(n_classes, len(CYBERGLOVE22_CHANNELS)))
    return base


def grasp_trace(rng: np.random.Generator, hold: np.ndarray, rest: np.ndarray,
                noise: float = 0.004, rest_s: float = 0.8, move_s: float = 0.5,
                hold_s: float = 1.0, release_s: float = 0.5):
    """(values, phases) of one grasp: rest, smooth motion, hold, release back to rest."""
    n_rest, n_move, n_hold, n_rel = (int(s * RATE) for s in (rest_s, move_s, hold_s, release_s))
    ramp = lambda n: 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, n))  # noqa: E731
    parts = [np.repeat(rest[None], n_rest, 0),
             rest + ramp(n_move)[:, None] * (hold - rest),
             np.repeat(hold[None], n_hold, 0),
             hold + ramp(n_rel)[:, None] * (rest - hold),
             np.repeat(rest[None], n_rest // 2, 0)]
    phases = (["rest"] * n_rest + ["reach"] * (n_move // 2) + ["close"] * (n_move - n_move // 2)
              + ["hold"] * n_hold + ["release"] * n_rel + ["rest"] * (n_rest // 2))
    values = np.concatenate(parts) + rng.normal(0, noise, size=(len(phases), len(rest)))
    return values, phases


def make_recording(rng, label: str, hold: np.ndarray, subject: str, trial: int,
                   spread: float = 0.05, with_phases: bool = True) -> Recording:
    """One labelled grasp recording in radians."""
    rest = 0.1 + rng.normal(0, 0.02, size=hold.shape)
    h = hold + rng.normal(0, spread, size=hold.shape)
    values, phases = grasp_trace(rng, h, rest)
    times = np.arange(len(values)) / RATE
    return Recording(times, values, CYBERGLOVE22_CHANNELS, units="rad", layout="cyberglove22",
                     rate_hz=RATE, labels=(label,) * len(values),
                     phases=tuple(phases) if with_phases else None,
                     meta={"subject": subject, "trial": trial, "grasp_type": label})


def write_set(root, rng, n_subjects=3, per_class=8, spread=0.05, classes=CLASSES):
    """Write subject folders of CSV recordings; returns the class hold postures."""
    from graspsim.glove.recording_io import write_recording

    postures = class_postures(rng, len(classes))
    for s in range(n_subjects):
        subj = f"s{s + 1:02d}"
        shift = rng.normal(0, 0.03, size=postures.shape[1])
        for c, label in enumerate(classes):
            for t in range(per_class):
                rec = make_recording(rng, label, postures[c] + shift, subj, t, spread)
                write_recording(rec, root / subj / f"{label}_{t:02d}.csv")
    return postures


@pytest.fixture(scope="session")
def synth_dir(tmp_path_factory):
    """A 3-subject x 3-class x 8-trial recording set on disk."""
    root = tmp_path_factory.mktemp("synth")
    write_set(root, np.random.default_rng(7))
    return root


@pytest.fixture(scope="session")
def synth_data(synth_dir):
    """The synthetic set as a Dataset (default features)."""
    from graspsim.classify.dataset import load_dataset

    return load_dataset([synth_dir])


def gaussian_blobs(rng, n_per_class=20, d=15, n_classes=5, sep=1.5):
    """Overlapping Gaussian classes in feature space (X, y)."""
    means = rng.normal(0, sep, size=(n_classes, d))
    X = np.concatenate([rng.normal(m, 1.0, size=(n_per_class, d)) for m in means])
    y = np.repeat(np.array([f"c{k}" for k in range(n_classes)]), n_per_class)
    return X, y


@pytest.fixture(scope="session")
def shipped_data():
    """Every shipped synthetic recording as a Dataset (default features), read once."""
    from graspsim.assets import data_dir
    from graspsim.classify.dataset import load_dataset

    return load_dataset([data_dir("recordings") / "synthetic"])
