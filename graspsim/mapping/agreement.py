"""How well a joint mapping makes the robot's fingertips follow the human's, and tuning it.

Fingertips of both hands are expressed in each hand's declared palm frame (z along the
fingers, x out of the palm face). The human hand is scaled to the robot's size (ratio of the
mean palm-to-fingertip distances at the zero pose), and fingers are paired by the mapping's
``fingers`` section (robot finger → human finger).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspsim.errors import SpecError
from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.spec import HandSpec
from graspsim.mapping.joints import JointMapping
from graspsim.types import CYBERGLOVE22_CHANNELS


@dataclass(frozen=True)
class Agreement:
    """Mean fingertip distance (m) over frames and paired fingers, with its per-finger split."""

    mean_distance: float
    per_finger: dict[str, float]
    scale: float


class FingertipComparer:
    """Computes paired fingertip positions of a human hand and a mapped robot hand."""

    def __init__(self, mapping: JointMapping, human: HandSpec):
        self.mapping, self.human = mapping, human
        if not mapping.fingers:
            raise SpecError(mapping.hand.source, "mapping.fingers",
                            "needs robot finger → human finger pairs to compare fingertips")
        self._robot_kin, self._human_kin = HandKinematics(mapping.hand), HandKinematics(human)
        robot_names = [f.name for f in mapping.hand.fingers]
        human_names = [f.name for f in human.fingers]
        for h in mapping.fingers.values():
            if h not in human_names:
                raise SpecError(mapping.hand.source, "mapping.fingers",
                                f"unknown human finger {h!r}")
        self.pairs = list(mapping.fingers.items())
        self._ri = [robot_names.index(r) for r, _ in self.pairs]
        self._hi = [human_names.index(h) for _, h in self.pairs]
        self._human_cols = [CYBERGLOVE22_CHANNELS.index(n) for n in human.independent_joints]
        zero_r = self._tips(self._robot_kin, mapping.hand.expand(np.zeros(len(
            mapping.hand.independent_joints))))
        zero_h = self._tips(self._human_kin, human.expand(np.zeros(len(human.independent_joints))))
        self.scale = float(np.linalg.norm(zero_r[self._ri], axis=-1).mean()
                           / np.linalg.norm(zero_h[self._hi], axis=-1).mean())

    @staticmethod
    def _tips(kin: HandKinematics, q: np.ndarray) -> np.ndarray:
        inv = np.linalg.inv(kin.palm_frame())
        tips = kin.fingertip_positions(q)
        return tips @ inv[:3, :3].T + inv[:3, 3]

    def human_tips(self, human_angles: np.ndarray) -> np.ndarray:
        """Scaled human fingertips (N, pairs, 3) for angles (N, 22) over CyberGlove-22 names."""
        q = self.human.expand(np.asarray(human_angles)[..., self._human_cols])
        return self.scale * self._tips(self._human_kin, q)[..., self._hi, :]

    def robot_tips(self, independent: np.ndarray) -> np.ndarray:
        """Robot fingertips (N, pairs, 3) for independent robot joint values (N, R)."""
        return self._tips(self._robot_kin, self.mapping.hand.expand(independent))[..., self._ri, :]

    def distances(self, human_angles: np.ndarray, mapping: JointMapping | None = None
                  ) -> np.ndarray:
        """Per-frame, per-pair fingertip distances (N, pairs) under a mapping (default own)."""
        m = mapping or self.mapping
        robot = self.robot_tips(m.independent(human_angles))
        return np.linalg.norm(robot - self.human_tips(human_angles), axis=-1)


def fingertip_agreement(mapping: JointMapping, human: HandSpec, human_angles: np.ndarray
                        ) -> Agreement:
    """Mean fingertip distance between the scaled human hand and the mapped robot hand."""
    comparer = FingertipComparer(mapping, human)
    d = comparer.distances(np.atleast_2d(human_angles))
    per = {r: float(d[:, i].mean()) for i, (r, _) in enumerate(comparer.pairs)}
    return Agreement(float(d.mean()), per, comparer.scale)


def tune_mapping(mapping: JointMapping, human: HandSpec, human_angles: np.ndarray,
                 regularisation: float = 1e-3, max_evaluations: int = 40,
                 max_frames: int = 120) -> tuple[JointMapping, Agreement, Agreement]:
    """Fit gains and offsets of the mapped joints by least squares on fingertip agreement.

    Only the weights a mapping already uses (and the offsets of mapped joints) are free;
    a small ridge term keeps them near their starting values. Returns the tuned mapping and
    the agreement before and after (over all frames). The fit uses at most ``max_frames``
    frames, evenly spaced: neighbouring glove frames carry almost the same posture.
    """
    from scipy.optimize import least_squares

    all_angles = np.atleast_2d(np.asarray(human_angles, dtype=float))
    keep = np.unique(np.linspace(0, len(all_angles) - 1, min(len(all_angles), max_frames))
                     .round().astype(int))
    angles = all_angles[keep]
    comparer = FingertipComparer(mapping, human)
    mask = mapping.matrix != 0.0
    mapped_rows = mask.any(axis=1)
    w0, b0 = mapping.matrix[mask], mapping.offset[mapped_rows]

    def unpack(x: np.ndarray) -> JointMapping:
        matrix = np.zeros_like(mapping.matrix)
        matrix[mask] = x[: w0.size]
        offset = mapping.offset.copy()
        offset[mapped_rows] = x[w0.size:]
        return mapping.with_parameters(matrix, offset)

    human_tips = comparer.human_tips(angles)  # fixed: only the robot side moves

    def residuals(x: np.ndarray) -> np.ndarray:
        trial = unpack(x)
        robot = comparer.robot_tips(trial.independent(angles))
        diff = (robot - human_tips).ravel()
        ridge = np.sqrt(regularisation) * (x - np.concatenate([w0, b0]))
        return np.concatenate([diff / np.sqrt(len(angles)), ridge])

    x0 = np.concatenate([w0, b0])
    fit = least_squares(residuals, x0, method="trf", max_nfev=max_evaluations)
    tuned = unpack(fit.x)
    before = fingertip_agreement(mapping, human, all_angles)
    after = fingertip_agreement(tuned, human, all_angles)
    return tuned, before, after
