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


@dataclass(frozen=True)
class SensorCharacterisation:
    """A glove's bench characterisation: dR/R0 = gauge e + gauge2 e^2, counts per dR/R0 and
    the traces' rest lengths (m). Used only by the ``linearised`` observation."""

    gauge: float
    gauge2: float
    counts_per_unit: float
    rest_length: np.ndarray

    def strain(self, counts: np.ndarray, rest_counts: np.ndarray) -> np.ndarray:
        """Invert the response: trace strain from counts and the glove-off counts."""
        r = np.maximum((np.asarray(counts, float) - rest_counts) / self.counts_per_unit, 0.0)
        return (-self.gauge + np.sqrt(self.gauge ** 2 + 4 * self.gauge2 * r)) / (2 * self.gauge2)


def synthetic_glove_characterisation() -> SensorCharacterisation:
    """The synthetic glove's characterisation (exact: an optimistic assumption)."""
    from graspsim.glove import stretch_synthetic as ss

    return SensorCharacterisation(ss.GAUGE, ss.GAUGE2, ss.COUNTS_PER_UNIT, ss.REST_LENGTH)


def rest_signal(rec: Recording) -> np.ndarray:
    """Mean counts while the glove is off (``rest`` frames)."""
    from graspsim.estimate.bones import label_runs

    runs = label_runs(rec, "rest")
    if not runs:
        raise RecordingError(f"{rec.source}: no 'rest' (glove off) frames")
    return np.mean([rec.values[r].mean(axis=0) for r in runs], axis=0)


OBSERVATIONS = ("counts", "linearised", "personal")
#: bounds of a wearer's per-trace gain (a trace that moved 30 % more or less than the
#: population's is a bad session, not a hand)
GAIN_RANGE = (0.7, 1.3)
#: the frames a wearer's gain is measured on: the refinement poses (``motion`` in an
#: auto-labelled live session). Adding the session's free motion made it worse (4.0 % mean
#: gain error against 2.6 %): free motion's range varies more than the poses' amplitude.
GAIN_LABELS = (*REFINEMENT_LABELS, "motion")


#: the leave-one-out refinements that fit the step weight run on every 10th sample (10x
#: faster; on seed 2 they reach 1.46 mm where every sample reaches 1.54 mm)
REFINE_LOO_EVERY = 10


def refinement_response(y: np.ndarray) -> np.ndarray:
    """How far each trace moved over the refinement poses: mean |observation| (9,)."""
    return np.abs(np.asarray(y, float)).mean(axis=0)


class StretchEstimator:
    """Everything calibrated across subjects; then applied to one wearer's session.

    ``observation="counts"`` (the seed): the Kalman filter sees counts minus the zero-pose
    counts. ``"linearised"`` (the seed's future work, a nonlinear sensor model): it sees the
    trace elongation per unit of hand size, from the glove's characterisation, which removes
    most of the pre-stretch dependence a per-group linear H cannot follow. ``"personal"``:
    the linearised observation divided by the wearer's own gain per trace (how far each trace
    moved over the refinement poses, against the population, shrunk by a regression fitted on
    the calibration subjects), and one Kalman model for everyone: the moment arms of a trace
    differ between wearers by more than the hand size explains.
    """

    def __init__(self, observation: str = "counts",
                 characterisation: SensorCharacterisation | None = None):
        self.observation = observation
        self.characterisation = characterisation

    def observe(self, counts: np.ndarray, zero: np.ndarray, rest: np.ndarray,
                hand_length_mm: float, gain: np.ndarray | None = None) -> np.ndarray:
        """The Kalman observation of counts (n, 9) given the zero-pose and glove-off counts
        (and, for ``personal``, the wearer's gain per trace from ``personalise``)."""
        if self.observation == "counts":
            return np.asarray(counts, float) - zero
        ch = self.characterisation
        d = (ch.strain(counts, rest) - ch.strain(zero, rest)) * ch.rest_length
        y = d * (190.0 / hand_length_mm) * 1e3  # mm of elongation for a 190 mm hand
        if self.observation == "personal":
            if gain is None:
                raise ValueError("the personal observation needs the wearer's gain "
                                 "(personalise(session)['gain'])")
            y = y / gain
        return y

    def session_observation(self, rec: Recording, hand_length_mm: float,
                            labels: tuple[str, ...], gain: np.ndarray | None = None
                            ) -> np.ndarray:
        """The observation of a session's frames with these labels (its own zero and rest)."""
        mask = np.isin(np.asarray(rec.labels), labels)
        return self.observe(rec.values[mask], zero_pose_signal(rec), rest_signal(rec),
                            hand_length_mm, gain)

    def wearer_gain(self, rec: Recording, hand_length_mm: float) -> np.ndarray:
        """Per-trace gain of a wearer from the refinement poses of a session (9,)."""
        if self.observation != "personal":
            return np.ones(9)
        y = self.session_observation(rec, hand_length_mm, GAIN_LABELS, np.ones(9))
        if not len(y):
            return np.ones(9)
        rho = refinement_response(y) / self.response_mean_
        return np.clip(self.gain_a_ + self.gain_b_ * rho, *GAIN_RANGE)

    def _fit_gain(self, population: list[PopulationSubject], lengths: np.ndarray) -> None:
        """Regress each calibration subject's own trace gain (true angles) on its response."""
        free = [np.asarray(p.session.labels) == "free" for p in population]
        ys = [self.session_observation(p.session, L, ("free",), np.ones(9))
              for p, L in zip(population, lengths, strict=True)]
        qs = [p.angles[m] for p, m in zip(population, free, strict=True)]
        X, Y = np.vstack(qs), np.vstack(ys)
        H0 = np.linalg.lstsq(X, Y, rcond=None)[0]  # pooled linear model (10, 9)
        own = np.array([[(y[:, c] @ (q @ H0)[:, c]) / max((q @ H0)[:, c] @ (q @ H0)[:, c],
                                                           1e-12) for c in range(9)]
                        for q, y in zip(qs, ys, strict=True)])
        resp = np.array([refinement_response(self.session_observation(
            p.session, L, GAIN_LABELS, np.ones(9)))
            for p, L in zip(population, lengths, strict=True)])
        self.response_mean_ = resp.mean(axis=0)
        rho = resp / self.response_mean_
        self.gain_b_ = np.array([np.polyfit(rho[:, c], own[:, c], 1)[0] for c in range(9)])
        self.gain_b_ = np.clip(self.gain_b_, 0.0, 1.5)
        self.gain_a_ = own.mean(axis=0) - self.gain_b_ * rho.mean(axis=0)

    def fit(self, population: list[PopulationSubject]) -> StretchEstimator:
        """Fit GP, refinement likelihood, prior covariance and per-group Kalman models."""
        if self.observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)}, "
                             f"got {self.observation!r}")
        if self.observation != "counts" and self.characterisation is None:
            self.characterisation = synthetic_glove_characterisation()
        if len(population) < 4:
            raise ValueError(f"need at least 4 calibration subjects, got {len(population)}")
        for p in population:
            check_session(p.session)
        X = np.array([initial_signal(p.session) for p in population])
        Y = np.array([p.bones_mm for p in population])
        self.gp_ = BoneLengthGP().fit(X, Y)
        loo, _ = leave_one_out(X, Y)
        self.prior_var_ = np.maximum(((loo - Y) ** 2).mean(axis=0), 1e-4)
        signals = [refinement_signals(p.session) for p in population]
        self.likelihood_ = SignalLikelihood().fit(Y, signals)
        self.refine_weight_ = self._fit_refine_weight(Y, signals, loo)
        self.loo_lengths_ = np.array([hand_length_from_bones(b) for b in loo])
        self.group_threshold_mm_ = float(np.median(self.loo_lengths_))
        self.alpha_abd_ = float(np.mean([p.alpha_abd for p in population]))
        self.gamma_roll_ = float(np.mean([p.gamma_roll for p in population]))
        return self.fit_angles(population)

    def _fit_refine_weight(self, Y: np.ndarray, signals: list[np.ndarray],
                           loo: np.ndarray) -> float:
        """How much of the refinement's step to take, by leave-one-out on the calibration
        subjects: refine each from its leave-one-out GP bones with a likelihood fitted
        without it, and take the least-squares scale of those steps towards its true bones,
        clipped to 0..1 (0: the refinement never helped; 1: Eqs. 6-10 as they stand)."""
        steps, wanted = [], []
        for j in range(len(Y)):
            keep = [k for k in range(len(Y)) if k != j]
            if not len(signals[j]):
                continue
            lik = SignalLikelihood().fit(Y[keep], [signals[k] for k in keep])
            traj, _ = refine(loo[j], np.diag(self.prior_var_), signals[j], lik,
                             every=REFINE_LOO_EVERY)
            steps.append(traj[-1] - loo[j])
            wanted.append(Y[j] - loo[j])
        D, R = np.array(steps), np.array(wanted)
        if not len(D) or float((D * D).sum()) <= 1e-12:
            return 1.0
        return float(np.clip((D * R).sum() / (D * D).sum(), 0.0, 1.0))

    def with_observation(self, observation: str,
                         population: list[PopulationSubject]) -> StretchEstimator:
        """A copy with the same bone model and another observation (its Kalman refitted)."""
        import copy

        other = copy.copy(self)
        other.observation = observation
        if observation != "counts" and other.characterisation is None:
            other.characterisation = synthetic_glove_characterisation()
        return other.fit_angles(population)

    def fit_angles(self, population: list[PopulationSubject]) -> StretchEstimator:
        """Fit the Kalman models (per hand-size group; one for ``personal``) and the gains."""
        lengths = self.loo_lengths_
        gains = [np.ones(9)] * len(population)
        if self.observation == "personal":
            self._fit_gain(population, lengths)
            gains = [self.wearer_gain(p.session, L) for p, L in zip(population, lengths,
                                                                       strict=True)]
        self.kalman_: dict[str, KalmanModel] = {}
        for group in ("small", "large"):
            qs, ys = [], []
            for p, L, g in zip(population, lengths, gains, strict=True):
                if self.observation != "personal" and self.group_of_length(L) != group:
                    continue
                qs.append(p.angles[np.asarray(p.session.labels) == "free"])
                ys.append(self.session_observation(p.session, L, ("free",), g))
            if not qs:
                raise ValueError(f"no calibration subject falls in the {group} group")
            if self.observation == "personal" and group == "large":
                self.kalman_[group] = self.kalman_["small"]  # one model for everyone
                continue
            self.kalman_[group] = fit_kalman(qs, ys, centre=self.observation == "personal")
        return self

    def group_of_length(self, hand_length_mm: float) -> str:
        """``small`` or ``large`` by the population's median hand length."""
        return "small" if hand_length_mm < self.group_threshold_mm_ else "large"

    def initial_bones(self, rec: Recording) -> np.ndarray:
        """Initial bone estimate (mm) from the don/doff part of a session."""
        check_session(rec)
        return self.gp_.predict(initial_signal(rec)[None])[0]

    def personalise(self, rec: Recording) -> dict:
        """Bones (initial and refined, mm), hand length, group and thumb offsets.

        The glove cannot see the thumb offsets: they are the calibration population's means
        (the Eq. 2-5 sweep needs motion capture, ``graspsim.estimate.thumb``).
        """
        check_session(rec)
        if rec.labels is None:  # a live recording: find don/doff and motion in the signal
            rec = auto_label(rec)
        x0 = self.initial_bones(rec)
        samples = refinement_signals(rec)
        refined = x0
        if len(samples):  # the step of Eqs. 6-10, scaled by the weight fitted in ``fit``
            traj, _ = refine(x0, np.diag(self.prior_var_), samples, self.likelihood_)
            refined = x0 + self.refine_weight_ * (traj[-1] - x0)
        length = hand_length_from_bones(refined)
        group = self.group_of_length(length)
        return {"initial_mm": x0, "refined_mm": refined, "group": group,
                "hand_length_mm": length, "rest_counts": rest_signal(rec),
                "gain": self.wearer_gain(rec, length),
                "alpha_abd": self.alpha_abd_, "gamma_roll": self.gamma_roll_,
                "refinement_samples": int(len(samples)), "observation": self.observation,
                "refine_weight": self.refine_weight_}

    def joint_filter(self, group: str) -> KalmanFilter:
        """A fresh Kalman filter of the group's model."""
        return KalmanFilter(self.kalman_[group])


#: the subject file's versions: 1 bones and thumb offsets; 2 adds the wearer's observation
#: (per-trace gain, glove-off counts and the calibration population they are relative to)
SUBJECT_FORMATS = ("graspsim-subject 1", "graspsim-subject 2")
#: glove-off counts a uint16 ADC can report
_COUNTS_RANGE = (0.0, 65535.0)


def subject_yaml(result: dict, source: str, calibration: dict | None = None) -> dict:
    """The personal-hand file: bones in metres (hand.yaml units), offsets in degrees; with a
    personal observation (and its ``calibration`` population) also the wearer's gain per
    trace and glove-off counts (format 2)."""
    personal = result.get("observation") == "personal"
    data = {"format": SUBJECT_FORMATS[1] if personal else SUBJECT_FORMATS[0],
            "source": source, "group": result["group"],
            "bones_m": {b: round(float(v) / 1e3, 6) for b, v in zip(BONES, result["refined_mm"],
                                                                       strict=True)},
            "initial_bones_m": {b: round(float(v) / 1e3, 6)
                                for b, v in zip(BONES, result["initial_mm"], strict=True)},
            "alpha_abd_deg": round(float(np.rad2deg(result["alpha_abd"])), 3),
            "gamma_roll_deg": round(float(np.rad2deg(result["gamma_roll"])), 3)}
    if personal:
        if calibration is None:
            raise ValueError("a personal subject file needs its calibration population "
                             "({'population': n, 'seed': s})")
        data["observation"] = "personal"
        data["calibration"] = {"population": int(calibration["population"]),
                               "seed": int(calibration["seed"])}
        data["gain"] = {c: round(float(g), 6) for c, g in zip(STRETCH9_CHANNELS, result["gain"],
                                                               strict=True)}
        data["rest_counts"] = {c: round(float(v), 3)
                               for c, v in zip(STRETCH9_CHANNELS, result["rest_counts"],
                                               strict=True)}
    return data


def _channel_values(path, data: dict, key: str, lo: float, hi: float, what: str) -> None:
    """Check a per-trace mapping: the nine stretch9 channels, each a number in [lo, hi]."""
    block = data.get(key)
    if not isinstance(block, dict) or set(block) != set(STRETCH9_CHANNELS):
        raise SpecError(path, key, f"expected the nine traces {', '.join(STRETCH9_CHANNELS)}")
    for c, v in block.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise SpecError(path, f"{key}.{c}", f"expected {what} ({lo:g}..{hi:g}), got {v!r}")


def load_subject(path: str | Path) -> dict:
    """Read a subject file written by ``graspsim glove personalise``; errors name the field."""
    from graspsim.model.fields import read_yaml_mapping

    data = read_yaml_mapping(Path(path), "subject (bones_m, alpha_abd_deg, gamma_roll_deg)")
    fmt = data.get("format", SUBJECT_FORMATS[0])  # hand-written files: bones only
    if fmt not in SUBJECT_FORMATS:
        raise SpecError(path, "format", f"expected one of {', '.join(SUBJECT_FORMATS)}, "
                        f"got {fmt!r}")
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
    obs = data.get("observation", "counts")
    if obs not in ("counts", "personal"):
        raise SpecError(path, "observation", f"expected counts or personal, got {obs!r}")
    if obs == "personal":
        if fmt == SUBJECT_FORMATS[0]:
            raise SpecError(path, "format", f"{fmt} carries no personal observation "
                            f"(written as {SUBJECT_FORMATS[1]})")
        _channel_values(path, data, "gain", *GAIN_RANGE, "a per-trace gain")
        _channel_values(path, data, "rest_counts", *_COUNTS_RANGE, "glove-off counts")
        cal = data.get("calibration")
        if not isinstance(cal, dict):
            raise SpecError(path, "calibration", "expected population and seed")
        for key, low in (("population", 4), ("seed", 0)):
            v = cal.get(key)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise SpecError(path, f"calibration.{key}",
                                f"expected an integer >= {low}, got {v!r}")
    return data


def subject_observation(data: dict) -> dict | None:
    """The personal observation of a loaded subject file (gain, rest counts, hand length mm,
    calibration), or None when it has only the counts observation."""
    if data.get("observation", "counts") != "personal":
        return None
    bones = np.array([float(data["bones_m"][b]) for b in BONES]) * 1e3
    return {"gain": np.array([float(data["gain"][c]) for c in STRETCH9_CHANNELS]),
            "rest_counts": np.array([float(data["rest_counts"][c]) for c in STRETCH9_CHANNELS]),
            "hand_length_mm": hand_length_from_bones(bones),
            "calibration": dict(data["calibration"])}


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
