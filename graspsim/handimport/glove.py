"""A glove mapping for an imported hand, fitted by fingertip agreement with the human hand.

The first mapping pairs robot and human fingers by name (thumb, index, middle, ring, little)
and joints by role, base to tip: the robot's flexion joints follow the human finger's
flexion sensors in order (the last robot joint takes the mean of the human joints left over),
an abduction joint follows the finger's glove abduction sensor (signed so that positive
human spread moves the robot finger away from the middle of the hand), the thumb's roll
joint follows ``thumb.rotation`` (signed toward opposition); every other joint is fixed at its
open value. ``graspsim.mapping.agreement.tune_mapping`` (what ``map tune`` runs) then fits
the gains and offsets so that the robot's fingertips follow the scaled human fingertips over
the human hand's own grasp postures (each grasp type's pre-shape to closed posture, 5 steps).
"""

from __future__ import annotations

import math

import numpy as np

from graspsim.handimport.roles import HandFrame
from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.spec import HandSpec
from graspsim.types import CYBERGLOVE22_CHANNELS

HUMAN_FLEXION = {"thumb": ("thumb.mcp", "thumb.ip"), "index": ("index.mcp", "index.pip",
                 "index.dip"), "middle": ("middle.mcp", "middle.pip", "middle.dip"),
                 "ring": ("ring.mcp", "ring.pip", "ring.dip"),
                 "little": ("little.mcp", "little.pip", "little.dip")}
HUMAN_ABDUCTION = {"thumb": "thumb_index.abduction", "index": "middle_index.abduction",
                   "ring": "ring_middle.abduction", "little": "little_ring.abduction"}
#: steps from each human grasp's pre-shape to its closed posture in the fitting set
STEPS = 5


def human_postures(human: HandSpec) -> np.ndarray:
    """(N, 22) CyberGlove-22 angle rows: the human hand's grasp postures, pre-shape to closed."""
    col = {n: i for i, n in enumerate(CYBERGLOVE22_CHANNELS)}
    rows = []
    for g in human.grasps.values():
        for t in np.linspace(0.0, 1.0, STEPS):
            row = np.zeros(len(col))
            for name in set(g.preshape) | set(g.closed):
                a, b = g.preshape.get(name, 0.0), g.closed.get(name, g.preshape.get(name, 0.0))
                if name in col:
                    row[col[name]] = (1 - t) * a + t * b
            rows.append(row)
    return np.array(rows)


def _spread_sign(frame: HandFrame, joint: str, centre: np.ndarray) -> float:
    """+1 when a positive rotation moves the finger's tip away from ``centre`` (palm frame)."""
    spec = frame.spec
    kin = HandKinematics(spec)
    k = [f.name for f in spec.fingers].index(frame.roles[joint].finger)
    j = spec.joint(joint)
    low, high = max(j.lower, -0.05), min(j.upper, 0.05)  # a small turn about zero
    before = kin.fingertip_positions(spec.expand({joint: low}))[k]
    after = kin.fingertip_positions(spec.expand({joint: high}))[k]
    return 1.0 if np.linalg.norm(after - centre) > np.linalg.norm(before - centre) else -1.0


def first_mapping(frame: HandFrame) -> dict:
    """The mapping section before tuning (radians), as hand.yaml holds it."""
    spec = frame.spec
    kin = HandKinematics(spec)
    tips = kin.fingertip_positions(spec.expand({}))
    names = [f.name for f in spec.fingers]
    non_thumb = [k for k, n in enumerate(names) if n != frame.thumb]
    centre = tips[non_thumb].mean(axis=0) if non_thumb else tips.mean(axis=0)
    joints: dict[str, dict] = {}
    fingers = {}
    for finger in spec.fingers:
        human = finger.name if finger.name in HUMAN_FLEXION else None
        if human is not None:
            fingers[finger.name] = human
        flex = [n for n in finger.joints if frame.roles[n].role == "flexion"
                and n not in spec.couplings]
        sources = HUMAN_FLEXION.get(human or "", ())
        for i, name in enumerate(flex):
            if not sources:
                break
            sign = frame.roles[name].sign
            if i < len(flex) - 1:
                src = {sources[min(i, len(sources) - 1)]: sign}
            else:
                left = sources[min(i, len(sources) - 1):]
                src = {s: round(sign / len(left), 6) for s in left}
            joints[name] = {"from": src}
        for name in finger.joints:
            role = frame.roles[name].role
            if name in spec.couplings or name in joints:
                continue
            if role == "abduction" and human in HUMAN_ABDUCTION:
                weight = _spread_sign(frame, name, centre)
                if human == "thumb":
                    weight = -weight  # the thumb's glove abduction spreads it from the index
                joints[name] = {"from": {HUMAN_ABDUCTION[human]: weight}}
            elif role == "roll" and human == "thumb" and name in frame.opposition:
                j = spec.joint(name)
                toward = 1.0 if frame.opposition[name] >= 0.5 * (j.lower + j.upper) else -1.0
                joints[name] = {"from": {"thumb.rotation": toward}}
    for name in spec.independent_joints:
        if name not in joints:
            j = spec.joint(name)
            joints[name] = {"fixed": float(min(max(0.0, j.lower), j.upper))}
    return {"source": "cyberglove22", "units": "rad", "fingers": fingers, "joints": joints}


def fitted_mapping(frame: HandFrame, human: HandSpec) -> tuple[dict, float, float]:
    """The tuned mapping section (degrees) and the mean fingertip distance before and after (m)."""
    from graspsim.mapping.agreement import tune_mapping
    from graspsim.mapping.joints import compile_mapping

    section = first_mapping(frame)
    if not section["fingers"]:
        return section, math.nan, math.nan
    mapping = compile_mapping(frame.spec, section)
    tuned, before, after = tune_mapping(mapping, human, human_postures(human))
    out = tuned.to_dict("deg")
    for entry in out["joints"].values():  # gain is folded into the weights; keep it short
        if "from" in entry:
            entry.pop("gain", None)
            entry["offset"] = round(entry["offset"], 3)
    return out, before.mean_distance, after.mean_distance
