"""Choose a robot hand's pre-shape from a recognised grasp type."""

from __future__ import annotations

from graspsim.types import UNKNOWN, GraspPrediction

NEUTRAL_POSE = "open"
#: The one confidence threshold: below this class probability a grasp type is "unknown".
CONFIDENCE_THRESHOLD = 0.5


def choose_preshape(
    prediction: GraspPrediction, hand, threshold: float = CONFIDENCE_THRESHOLD
) -> tuple[str, dict[str, float]]:
    """(grasp type or "unknown", pre-shape posture over the hand's independent joints).

    The hand's ``grasps[type].preshape`` when the predicted type's probability reaches
    ``threshold`` and the hand knows that type; otherwise "unknown" and the neutral
    ``hand.poses["open"]`` posture.
    """
    if not 0.0 <= threshold <= 1.0:
        raise ValueError(f"threshold must be in [0, 1], got {threshold}")
    p = float(prediction.probabilities.get(prediction.label, 0.0))
    grasps = getattr(hand, "grasps", {}) or {}
    if prediction.label != UNKNOWN and p >= threshold and prediction.label in grasps:
        return prediction.label, dict(grasps[prediction.label].preshape)
    return UNKNOWN, dict(hand.poses[NEUTRAL_POSE])
