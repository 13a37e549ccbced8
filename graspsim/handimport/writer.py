"""The hand.yaml of an imported hand: every inferred field with a comment saying how it was
found, and a header listing what could not be inferred (the fields a user may edit)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import yaml

from graspsim.handimport.offsets import OFFSET_HOW
from graspsim.handimport.roles import HandFrame
from graspsim.handimport.tree import HandTree


@dataclass
class GraspEntry:
    """One grasp type's postures (radians) and how they were found."""

    preshape: dict[str, float]
    closed: dict[str, float]
    how: str
    approach: dict = field(default_factory=dict)  # planner approach overrides (lengths m, rad)


@dataclass
class ImportedHand:
    """Everything the writer puts into hand.yaml."""

    name: str
    source: str  # the URDF imported, as given
    collision: str
    shapes_note: str
    tree: HandTree
    frame: HandFrame
    poses: dict[str, dict[str, float]]
    grasps: dict[str, GraspEntry]
    mapping: dict | None
    mapping_how: str
    notes: list[str] = field(default_factory=list)


def _flow(values: dict) -> str:
    return yaml.safe_dump(values, default_flow_style=True, width=10 ** 6, sort_keys=False).strip()


def _deg(posture: dict[str, float], spec) -> dict[str, float]:
    """Degrees to 0.01, rounded inward at a joint limit (the file must stay inside them)."""
    out = {}
    for k, v in posture.items():
        j = spec.joint(k)
        d = round(math.degrees(v), 2)
        if math.radians(d) < j.lower:
            d = math.ceil(math.degrees(j.lower) * 100.0) / 100.0
        if math.radians(d) > j.upper:
            d = math.floor(math.degrees(j.upper) * 100.0) / 100.0
        out[k] = d
    return out


def _vec(values, digits: int = 6) -> str:
    return "[" + ", ".join(f"{round(float(v), digits) + 0.0:g}" for v in values) + "]"


def hand_yaml(h: ImportedHand) -> str:
    """The commented hand.yaml text (deterministic: the same import gives the same bytes)."""
    fr, tree, spec = h.frame, h.tree, h.frame.spec
    notes = list(fr.notes) + h.notes
    lines = [
        f"# {h.name}: written by `graspsim hands import {h.source}`. Angles in degrees, lengths",
        "# in metres. Each inferred field says how it was found (re-run the import, or edit a",
        "# field and run `graspsim hands check` on this folder).",
        "# Not inferred:",
        "# - grasps.*.approach of the hook, lateral pinch and chuck: where the object sits in",
        "#   the palm frame comes from the planner's default rules (graspsim.sim.planner.",
        "#   APPROACH); only a flip, a tilt, a hook from below or a key pinch across the thin",
        "#   side are tried, and kept where they hold more often (see each grasp's comment).",
        "#   The power and cylindrical offset is inferred (where the closed fingertips meet)",
        "#   and kept only where it holds more often than the default rule",
        "# - joint efforts, masses and inertias: as the URDF gives them",
    ]
    lines += [f"# - {n}" for n in notes]
    lines += [
        f"name: {h.name}",
        "description: " + yaml.safe_dump(
            f"Imported from {h.source} by graspsim hands import ({len(spec.fingers)} fingers, "
            f"{len(spec.independent_joints)} independent joints, {len(spec.couplings)} mimic "
            f"joints). {h.shapes_note}", width=10 ** 6).strip().removesuffix("...").strip(),
        "units: deg",
        f"urdf: hand.urdf  # the URDF rewritten here ({h.shapes_note})",
        f"palm_link: {tree.root}  # the URDF's root link: the one link that is no joint's child",
    ]
    xyz, rpy = spec.palm_frame
    lines += [
        f"palm_frame:  # {fr.palm_how}",
        f"  xyz: {_vec(xyz)}",
        f"  rpy: {_vec([math.degrees(v) for v in rpy], 4)}",
        f"approach_axis: [1, 0, 0]  # palm frame x: {fr.approach_how}",
    ]
    if spec.couplings:
        lines.append("# couplings: the URDF's <mimic> joints ("
                     + ", ".join(f"{f} = {c.ratio:g} x {c.follows}"
                                 + (f" + {c.offset:g}" if c.offset else "")
                                 for f, c in spec.couplings.items()) + ")")
    if tree.palm_joints:
        lines.append("# palm joints (shared by several fingers): " + ", ".join(tree.palm_joints))
    if tree.ignored_leaves:
        lines.append("# leaf links with no movable joint of their own (not fingers): "
                     + ", ".join(tree.ignored_leaves))
    lines.append("fingers:")
    by_leaf = {f.tip_link: f for f in tree.fingers}
    for finger in spec.fingers:
        tf = by_leaf[finger.tip_link]
        why = (f"thumb: {fr.thumb_how}" if finger.name == fr.thumb
               else "named by its base's place across the palm from the thumb side")
        lines.append(f"- name: {finger.name}  # chain {tree.root} -> {tf.leaf}; {why}")
        roles = ", ".join(f"{n} {fr.roles[n].role}"
                          + (" (mimic)" if n in spec.couplings else "")
                          + (f" closing {'+' if fr.roles[n].sign > 0 else '-'}"
                             if fr.roles[n].role == "flexion" else "")
                          for n in finger.joints)
        lines.append(f"  # joints base to tip: {roles}")
        lines += [
            "  tip:",
            f"    link: {finger.tip_link}  # the deepest link after the finger's last movable "
            "joint with a collision shape",
            f"    point: {_vec(finger.tip_point)}  # {tf.tip_how}",
        ]
    lines.append("poses:  # open: every joint at 0 clipped into its limits; closed: the power "
                 "grasp's closed posture")
    for pose, values in h.poses.items():
        lines.append(f"  {pose}: {_flow(_deg(values, spec))}")
    lines.append("grasps:")
    for gtype, g in h.grasps.items():
        lines += [f"  {gtype}:  # {g.how}",
                  f"    preshape: {_flow(_deg(g.preshape, spec))}",
                  f"    closed: {_flow(_deg(g.closed, spec))}"]
        if g.approach:
            shown = {k: round(math.degrees(v), 2) if k == "tilt" else
                     [round(float(x), 4) + 0.0 for x in v] if k == "offset" else v
                     for k, v in g.approach.items()}
            why = "tried with this posture and kept where it held more often (see above)"
            if "offset" in g.approach:
                why = f"{OFFSET_HOW}; {why}"
            lines.append(f"    approach: {_flow(shown)}  # {why}")
    if h.mapping:
        lines.append(f"mapping:  # {h.mapping_how}")
        body = yaml.safe_dump(h.mapping, sort_keys=False, width=100, default_flow_style=None)
        lines += ["  " + line for line in body.splitlines()]
    else:
        lines.append(f"mapping: {{}}  # {h.mapping_how}")
    return "\n".join(lines) + "\n"
