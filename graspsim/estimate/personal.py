"""A stretch-glove estimator calibrated on a population: bones, refinement, Kalman per group.

``StretchEstimator.fit(population)`` learns everything seed 001 calibrates across subjects;
``personalise(session)`` turns one don/doff + refinement session into the wearer's bones (mm),
hand-size group and thumb offsets; ``joint_filter(group)`` gives the group's Kalman filter.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import RecordingError, SpecError
from graspsim.estimate.bones import (
    BoneLengthGP,
    auto_label,
    initial_signal,
    leave_one_out,
    zero_pose_signal,
)
from graspsim.estimate.kalman import KalmanFilter, KalmanModel, fit_kalman
from graspsim.estimate.refine import SignalLikelihood, refine
from graspsim.hands.hand10 import BONE_RATIOS_SUM, BONES
from graspsim.types import STRETCH9_CHANNELS, Recording

REFINEMENT_LABELS = ("thumb_ip_flex", "thumb_mcp_flex", "thumb_cmc_flex", "thumb_cmc_abd",
                     "finger_pip_flex", "finger_mcp_flex", "finger_abd", "fist")


def hand_length_from_bones(bones_mm: np.ndarray) -> float:
    """Hand length (mm) implied by ten bone lengths (their sum over the Buchholz ratios)."""
    return float(np.sum(bones_mm) / BONE_RATIOS_SUM)


def refinement_signals(rec: Recording) -> np.ndarray:
    """Frames recorded during the eight refinement poses (k, 9); ``motion`` if auto-labelled."""
    if rec.labels is None:
        raise RecordingError(f"{rec.source}: the session has no label column")
    mask = np.isin(np.asarray(rec.labels), (*REFINEMENT_LABELS, "motion"))
    return rec.values[mask]


@dataclass
class PopulationSubject:
    """One calibration subject: a session, its true bones (mm) and joint angles (rad)."""

    session: Recording
    bones_mm: np.ndarray
    angles: np.ndarray
    alpha_abd: float
    gamma_roll: float


def check_session(rec: Recording) -> None:
    """A stretch session must hold the nine stretch9 channels in raw counts."""
    if tuple(rec.channels) != STRETCH9_CHANNELS or rec.units != "raw":
        raise RecordingError(f"{rec.source}: expected raw stretch9 counts (channels "
                             f"{', '.join(STRETCH9_CHANNELS)}), got {rec.layout} in {rec.units}")


class StretchEstimator:
    """Everything calibrated across subjects; then applied to one wearer's session."""

    def fit(self, population: list[PopulationSubject]) -> StretchEstimator:
        """Fit GP, refinement likelihood, prior covariance and per-group Kalman models."""
        if len(population) < 4:
            raise ValueError(f"need at least 4 calibration subjects, got {len(population)}")
        for p in population:
            check_session(p.session)
        X = np.array([initial_signal(p.session) for p in population])
        Y = np.array([p.bones_mm for p in population])
        self.gp_ = BoneLengthGP().fit(X, Y)
        loo, _ = leave_one_out(X, Y)
        self.prior_var_ = np.maximum(((loo - Y) ** 2).mean(axis=0), 1e-4)
        self.likelihood_ = SignalLikelihood().fit(Y, [refinement_signals(p.session)
                                                      for p in population])
        lengths = np.array([hand_length_from_bones(b) for b in loo])
        self.group_threshold_mm_ = float(np.median(lengths))
        self.alpha_abd_ = float(np.mean([p.alpha_abd for p in population]))
        self.gamma_roll_ = float(np.mean([p.gamma_roll for p in population]))
        self.kalman_: dict[str, KalmanModel] = {}
        for group in ("small", "large"):
            members = [p for p, L in zip(population, lengths, strict=True)
                       if self.group_of_length(L) == group]
            if not members:
                raise ValueError(f"no calibration subject falls in the {group} group")
            qs, ys = [], []
            for p in members:
                mask = np.asarray(p.session.labels) == "free"
                qs.append(p.angles[mask])
                ys.append(p.session.values[mask] - zero_pose_signal(p.session))
            self.kalman_[group] = fit_kalman(qs, ys)
        return self

    def group_of_length(self, hand_length_mm: float) -> str:
        """``small`` or ``large`` by the population's median hand length."""
        return "small" if hand_length_mm < self.group_threshold_mm_ else "large"

    def initial_bones(self, rec: Recording) -> np.ndarray:
        """Initial bone estimate (mm) from the don/doff part of a session."""
        check_session(rec)
        return self.gp_.predict(initial_signal(rec)[None])[0]

    def personalise(self, rec: Recording) -> dict:
        """Bones (initial and refined, mm), group, thumb offsets and error trace inputs."""
        check_session(rec)
        if rec.labels is None:  # a live recording: find don/doff and motion in the signal
            rec = auto_label(rec)
        x0 = self.initial_bones(rec)
        samples = refinement_signals(rec)
        refined = x0
        if len(samples):
            traj, _ = refine(x0, np.diag(self.prior_var_), samples, self.likelihood_)
            refined = traj[-1]
        group = self.group_of_length(hand_length_from_bones(refined))
        return {"initial_mm": x0, "refined_mm": refined, "group": group,
                "alpha_abd": self.alpha_abd_, "gamma_roll": self.gamma_roll_,
                "refinement_samples": int(len(samples))}

    def joint_filter(self, group: str) -> KalmanFilter:
        """A fresh Kalman filter of the group's model."""
        return KalmanFilter(self.kalman_[group])


def subject_yaml(result: dict, source: str) -> dict:
    """The personal-hand file: bones in metres (hand.yaml units), offsets in degrees."""
    return {"format": "graspsim-subject 1", "source": source, "group": result["group"],
            "bones_m": {b: round(float(v) / 1e3, 6) for b, v in zip(BONES, result["refined_mm"],
                                                                       strict=True)},
            "initial_bones_m": {b: round(float(v) / 1e3, 6)
                                for b, v in zip(BONES, result["initial_mm"], strict=True)},
            "alpha_abd_deg": round(float(np.rad2deg(result["alpha_abd"])), 3),
            "gamma_roll_deg": round(float(np.rad2deg(result["gamma_roll"])), 3)}


def load_subject(path: str | Path) -> dict:
    """Read a subject file written by ``graspsim glove personalise``; errors name the field."""
    from graspsim.yamlfile import read_yaml_mapping

    data = read_yaml_mapping(Path(path), "subject (bones_m, alpha_abd_deg, gamma_roll_deg)")
    bones = data.get("bones_m")
    if not isinstance(bones, dict) or set(bones) != set(BONES):
        raise SpecError(path, "bones_m", f"expected the ten bones {', '.join(BONES)}")
    for b, v in bones.items():
        if not isinstance(v, (int, float)) or not 0.005 <= v <= 0.15:
            raise SpecError(path, f"bones_m.{b}",
                            f"expected a length in m (0.005..0.15), got {v!r}")
    for key in ("alpha_abd_deg", "gamma_roll_deg"):
        if not isinstance(data.get(key), (int, float)):
            raise SpecError(path, key, "expected a number (degrees)")
    return data


def synthetic_population(n_subjects: int, rng) -> tuple[list, list[PopulationSubject]]:
    """Synthetic subjects and their calibration sessions (graspsim.glove.stretch_synthetic)."""
    from graspsim.glove.stretch_synthetic import make_stretch_subjects, session_with_truth

    subjects = make_stretch_subjects(n_subjects, rng)
    pop = []
    for s in subjects:
        rec, angles = session_with_truth(s, rng)
        pop.append(PopulationSubject(rec, s.bones * 1e3, angles, s.alpha_abd, s.gamma_roll))
    return subjects, pop


def human_params_from_subject(data: dict) -> dict:
    """Arguments of ``human_hand_data`` for a subject file: bones, hand length, thumb offsets.

    The ring and little fingers, which the glove does not sense, scale with the hand length.
    """
    from graspsim.hands.hand10 import MIDDLE_MB_RATIO

    b = {k: float(v) for k, v in data["bones_m"].items()}
    length = hand_length_from_bones(np.array([b[k] for k in BONES]) * 1e3) / 1e3
    bones = {"thumb": [b["thumb.mb"], b["thumb.pp"], b["thumb.dp"]],
             "index": [b["index.mb"], b["index.pp"], b["index.mp"], b["index.dp"]],
             "middle": [b["index.mb"] * MIDDLE_MB_RATIO, b["middle.pp"], b["middle.mp"],
                        b["middle.dp"]]}
    return {"hand_length": float(np.clip(length, 0.08, 0.30)), "bone_lengths": bones,
            "alpha_deg": float(data["alpha_abd_deg"]), "gamma_deg": float(data["gamma_roll_deg"])}
