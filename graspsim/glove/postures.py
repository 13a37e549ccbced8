"""Human hold postures of the five grasp types over the 22 CyberGlove joints (degrees).

Each type has a base hold posture at a reference object size, a slope per centimetre of
object size, per-object adjustments, and a few *modes*: correlated joint-group variations
that are characteristic of the type (how people actually vary when they repeat a grasp).
The reasoning behind each entry is in docs/recordings.md ("Synthetic subjects").
DIP angles are not listed: they follow DIP ~= 2/3 PIP (applied by the generator).
"""

from __future__ import annotations

from dataclasses import dataclass

FINGERS = ("index", "middle", "ring", "little")

#: Shipped objects (contracts.md) by grasp type, and their grasp-relevant size in metres:
#: bar/handle diameter, ball/box/bottle/can width, card/key thickness, pen-cap/sphere width.
OBJECTS_BY_TYPE: dict[str, tuple[str, str]] = {
    "hook": ("handle_bar", "bag_handle"),
    "power": ("ball_80", "box_70"),
    "cylindrical": ("bottle_60", "can_66"),
    "lateral_pinch": ("card", "key_plate"),
    "chuck": ("pen_cap", "sphere_25"),
}
OBJECT_SIZE_M: dict[str, float] = {
    "handle_bar": 0.030, "bag_handle": 0.015, "ball_80": 0.080, "box_70": 0.070,
    "bottle_60": 0.060, "can_66": 0.066, "card": 0.001, "key_plate": 0.003,
    "pen_cap": 0.015, "sphere_25": 0.025,
}


def fingers(mcp: float | None = None, pip: float | None = None) -> dict[str, float]:
    """The same MCP/PIP value on all four fingers."""
    out: dict[str, float] = {}
    for f in FINGERS:
        if mcp is not None:
            out[f"{f}.mcp"] = mcp
        if pip is not None:
            out[f"{f}.pip"] = pip
    return out


@dataclass(frozen=True)
class HoldPostureModel:
    """Hold posture model of one grasp type (degrees; unlisted joints 0)."""

    base: dict[str, float]
    ref_size_m: float
    slope_per_cm: dict[str, float]
    modes: tuple[tuple[float, dict[str, float]], ...]  # (std deg, joint weights)
    object_adjust: dict[str, dict[str, float]]


#: Relaxed rest posture before a trial (hand lying open on the table, slight flexion).
REST_DEG: dict[str, float] = {
    **fingers(12, 15), "thumb.rotation": 15, "thumb.mcp": 8, "thumb.ip": 8,
    "thumb_index.abduction": 25, "middle_index.abduction": 4, "ring_middle.abduction": 3,
    "little_ring.abduction": 6, "palm.arch": 5, "wrist.flexion": 0.0, "wrist.abduction": 0.0,
}

POSTURES: dict[str, HoldPostureModel] = {
    # Hook: fingers hang from the handle on flexed PIP/DIP with MCPs near straight; the thumb
    # rests passively. A thicker bar moves flexion from PIP to MCP.
    "hook": HoldPostureModel(
        base={"index.mcp": 18, "index.pip": 82, "middle.mcp": 20, "middle.pip": 88,
              "ring.mcp": 20, "ring.pip": 86, "little.mcp": 18, "little.pip": 80,
              "thumb.rotation": 20, "thumb.mcp": 12, "thumb.ip": 15,
              "thumb_index.abduction": 30, "middle_index.abduction": 2,
              "ring_middle.abduction": 2, "little_ring.abduction": 4, "palm.arch": 6,
              "wrist.flexion": -12, "wrist.abduction": 5},
        ref_size_m=0.022,
        slope_per_cm={**fingers(5, -9)},
        modes=((9.0, {**fingers(1.0, -0.7)}),  # hang on the MCPs vs on the PIPs
               (8.0, {"thumb.rotation": 1.0, "thumb_index.abduction": 0.8, "thumb.mcp": 0.6,
                      "thumb.ip": 0.5})),  # where the idle thumb rests
        object_adjust={},
    ),
    # Power: the whole hand around a large object with palm contact and the thumb opposed;
    # a ball spreads the fingers and cups the palm, a box much less so.
    "power": HoldPostureModel(
        base={"index.mcp": 34, "index.pip": 38, "middle.mcp": 37, "middle.pip": 42,
              "ring.mcp": 38, "ring.pip": 42, "little.mcp": 38, "little.pip": 40,
              "thumb.rotation": 48, "thumb.mcp": 22, "thumb.ip": 26,
              "thumb_index.abduction": 46, "middle_index.abduction": 14,
              "ring_middle.abduction": 12, "little_ring.abduction": 18, "palm.arch": 28,
              "wrist.flexion": 5, "wrist.abduction": 0},
        ref_size_m=0.075,
        slope_per_cm={**fingers(-4, -5), "thumb.rotation": -2, "thumb_index.abduction": 1.5,
                      "middle_index.abduction": 1.0, "little_ring.abduction": 1.0},
        modes=((10.0, {**fingers(1.0, 1.0), "palm.arch": 0.6, "thumb.mcp": 0.5,
                       "thumb.ip": 0.5}),  # how tightly the hand wraps
               (5.0, {"middle_index.abduction": 1.0, "ring_middle.abduction": 1.0,
                      "little_ring.abduction": 1.2, "thumb_index.abduction": 0.8})),  # spread
        object_adjust={"box_70": {"middle_index.abduction": -5, "ring_middle.abduction": -4,
                                  "little_ring.abduction": -6, "palm.arch": -12,
                                  "index.mcp": 8, "middle.mcp": 8, "ring.mcp": 8,
                                  "little.mcp": 8}},
    ),
    # Cylindrical: fingers and thumb wrapped around a bottle/can, fingers adducted and
    # parallel; the little finger closes further than the index on a straight cylinder.
    "cylindrical": HoldPostureModel(
        base={"index.mcp": 44, "index.pip": 58, "middle.mcp": 47, "middle.pip": 62,
              "ring.mcp": 48, "ring.pip": 63, "little.mcp": 50, "little.pip": 62,
              "thumb.rotation": 45, "thumb.mcp": 25, "thumb.ip": 33,
              "thumb_index.abduction": 40, "middle_index.abduction": 1,
              "ring_middle.abduction": 1, "little_ring.abduction": 2, "palm.arch": 18,
              "wrist.flexion": 5, "wrist.abduction": -5},
        ref_size_m=0.063,
        slope_per_cm={**fingers(-5, -7), "thumb.rotation": -2, "thumb_index.abduction": 2},
        modes=((7.0, {"index.mcp": -1.0, "index.pip": -1.0, "middle.mcp": -0.3,
                      "middle.pip": -0.3, "ring.mcp": 0.4, "ring.pip": 0.4,
                      "little.mcp": 1.0, "little.pip": 1.0}),  # closure gradient along fingers
               (6.0, {"thumb.ip": 1.0, "thumb.mcp": 0.8, "thumb.rotation": 0.5}),  # thumb wrap
               (6.0, {**fingers(0.6, 1.0)})),  # grip force / wrap depth
        object_adjust={},
    ),
    # Lateral pinch: the thumb pad presses a card or key against the radial side of the
    # flexed index; the other fingers curl out of the way. The thumb stays adducted.
    "lateral_pinch": HoldPostureModel(
        base={"index.mcp": 50, "index.pip": 62, "middle.mcp": 62, "middle.pip": 82,
              "ring.mcp": 66, "ring.pip": 86, "little.mcp": 66, "little.pip": 82,
              "thumb.rotation": 32, "thumb.mcp": 26, "thumb.ip": 30,
              "thumb_index.abduction": 20, "middle_index.abduction": 2,
              "ring_middle.abduction": 2, "little_ring.abduction": 3, "palm.arch": 15,
              "wrist.flexion": 0, "wrist.abduction": 0},
        ref_size_m=0.002,
        slope_per_cm={"thumb_index.abduction": 6, "thumb.ip": -4},
        modes=((8.0, {"thumb.ip": 1.0, "thumb.mcp": -0.5}),  # pad vs tip pressing
               (7.0, {"index.mcp": 1.0, "index.pip": 1.0}),  # how far the index curls
               (10.0, {"middle.mcp": 1.0, "middle.pip": 1.0, "ring.mcp": 1.0, "ring.pip": 1.0,
                       "little.mcp": 1.0, "little.pip": 1.0})),  # how tucked the others are
        object_adjust={},
    ),
    # Chuck: thumb, index and middle tips meet around a small object (three-jaw chuck);
    # the thumb is opposed; ring and little either curl or follow the middle finger.
    "chuck": HoldPostureModel(
        base={"index.mcp": 42, "index.pip": 44, "middle.mcp": 46, "middle.pip": 50,
              "ring.mcp": 52, "ring.pip": 64, "little.mcp": 52, "little.pip": 62,
              "thumb.rotation": 48, "thumb.mcp": 30, "thumb.ip": 20,
              "thumb_index.abduction": 32, "middle_index.abduction": -5,
              "ring_middle.abduction": 3, "little_ring.abduction": 5, "palm.arch": 20,
              "wrist.flexion": 0, "wrist.abduction": 0},
        ref_size_m=0.020,
        slope_per_cm={"index.pip": -6, "middle.pip": -6, "index.mcp": -3, "middle.mcp": -3,
                      "thumb_index.abduction": 4, "thumb.ip": -3},
        modes=((14.0, {"ring.mcp": 1.0, "ring.pip": 1.0, "little.mcp": 1.0,
                       "little.pip": 1.0}),  # ring/little curled or following
               (7.0, {"index.pip": 1.0, "middle.pip": 1.0, "thumb.ip": -0.6}),  # where tips meet
               (6.0, {"thumb.rotation": 1.0, "thumb_index.abduction": 0.8})),  # opposition
        object_adjust={},
    ),
}

#: Physiological limits (degrees) the generated true angles are clipped to (facts.md 4).
LIMITS_DEG: dict[str, tuple[float, float]] = {
    "mcp": (-10, 95), "pip": (0, 115), "dip": (0, 90), "thumb.rotation": (-10, 90),
    "thumb.mcp": (-5, 70), "thumb.ip": (-10, 85), "thumb_index.abduction": (0, 80),
    "abduction": (-10, 30), "palm.arch": (0, 50), "wrist.flexion": (-60, 70),
    "wrist.abduction": (-20, 30),
}


def limits_for(channel: str) -> tuple[float, float]:
    """Clip range (deg) of one channel."""
    if channel in LIMITS_DEG:
        return LIMITS_DEG[channel]
    return LIMITS_DEG[channel.split(".")[-1]]
