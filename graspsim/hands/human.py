"""The parametric human hand: a generator that writes a hand.yaml (then the common URDF writer).

22 joints, one per CyberGlove-22 channel and named exactly like ``CYBERGLOVE22_CHANNELS``.
Segment lengths follow Buchholz et al. 1992 ratios of hand length (facts.md §4) unless explicit
bone lengths are given. The thumb carries seed 001's offsets: the metacarpal's abduction offset
``alpha`` (in the palm plane, from the fingers' direction) and the proximal phalanx's roll
offset ``gamma`` about its own axis. Frames: palm link at the wrist centre, z toward the
fingers, y toward the thumb (right hand), x out of the palm; fingers flex toward +x.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from graspsim.errors import SpecError
from graspsim.types import CYBERGLOVE22_CHANNELS, GRASP_TYPES

#: Buchholz, Armstrong & Goldstein 1992: segment lengths as fractions of hand length.
BUCHHOLZ_RATIOS: dict[str, tuple[float, ...]] = {
    "thumb": (0.251, 0.196, 0.158),  # metacarpal, proximal, distal
    "index": (0.374, 0.265, 0.143, 0.097),  # metacarpal, proximal, middle, distal
    "middle": (0.373, 0.277, 0.170, 0.108),
    "ring": (0.336, 0.259, 0.165, 0.107),
    "little": (0.295, 0.206, 0.117, 0.093),
}
DEFAULT_HAND_LENGTH = 0.19  # m, a typical male hand (facts §4)
#: Seed 001 identifies alpha/gamma per subject and publishes no population values: these
#: defaults are assumptions (degrees).
DEFAULT_ALPHA_DEG = 40.0
DEFAULT_GAMMA_DEG = -70.0
DENSITY = 1100.0  # kg/m^3, soft tissue and bone together (assumption)
SKIN = [0.93, 0.76, 0.65, 1.0]
#: Lateral MCP positions (m, for a 190 mm hand) and finger radii as fractions of hand length.
_MCP_Y = {"index": 0.031, "middle": 0.010, "ring": -0.011, "little": -0.030}
_RADIUS = {"thumb": 0.052, "index": 0.045, "middle": 0.046, "ring": 0.043, "little": 0.038}
#: Spreading direction of each abduction channel (+1: toward +y, the thumb side).
_ABDUCTION = {"index": ("middle_index.abduction", -1), "ring": ("ring_middle.abduction", 1),
              "little": ("little_ring.abduction", 1)}


def _r(x: float) -> float:
    return round(float(x), 6) + 0.0


def _cap(a, b, radius):
    return {"type": "capsule", "radius": _r(radius), "from": [_r(v) for v in a],
            "to": [_r(v) for v in b]}


def _knuckle(name: str, radius: float) -> dict:
    """A massive-enough, shape-less (visual only) link between two joints at one point."""
    return {"name": name, "mass": 0.005, "collision": [],
            "visual": [{"type": "sphere", "radius": _r(radius)}]}


def _joint(name, origin, axis, limits, link, effort=2.0, velocity=4.0, parent=None):
    j = {"name": name}
    if parent:
        j["parent"] = parent
    j.update({"origin": origin, "axis": axis, "limits": limits, "effort": effort,
              "velocity": velocity, "link": link})
    return j


def bone_lengths_for(hand_length: float) -> dict[str, list[float]]:
    """Bone lengths (m) of every finger for a hand length (Buchholz ratios)."""
    return {f: [_r(r * hand_length) for r in ratios] for f, ratios in BUCHHOLZ_RATIOS.items()}


def _finger(f: str, L: float, s: float, bones: list[float], parent: str, base: list[float]):
    meta, prox, mid, dist = bones
    rad = _RADIUS[f] * L / 2
    joints = []
    flex_parent = parent
    if f in _ABDUCTION:
        channel, sign = _ABDUCTION[f]
        joints.append(_joint(channel, {"xyz": base}, [sign, 0, 0], [-10, 25],
                             _knuckle(f"{f}_knuckle", rad * 0.6), parent=parent))
        flex_origin = {}
        flex_parent = None
    else:
        flex_origin = {"xyz": base}
    joints.append(_joint(f"{f}.mcp", flex_origin, [0, 1, 0], [-10, 90],
                         {"name": f"{f}_proximal", "density": DENSITY,
                          "collision": [_cap([0, 0, rad * 1.25], [0, 0, prox - rad * 0.5], rad)]},
                         parent=flex_parent))
    joints.append(_joint(f"{f}.pip", {"xyz": [0, 0, _r(prox)]}, [0, 1, 0], [0, 110],
                         {"name": f"{f}_middle", "density": DENSITY,
                          "collision": [_cap([0, 0, rad * 0.55], [0, 0, mid - rad * 0.5],
                                             rad * 0.92)]}, effort=1.5))
    joints.append(_joint(f"{f}.dip", {"xyz": [0, 0, _r(mid)]}, [0, 1, 0], [0, 90],
                         {"name": f"{f}_distal", "density": DENSITY,
                          "collision": [_cap([0, 0, rad * 0.5], [0, 0, dist - rad * 0.85],
                                             rad * 0.85)]}, effort=1.0))
    tip = {"link": f"{f}_distal", "point": [0, 0, _r(dist)]}
    return {"name": f, "tip": tip, "joints": joints}


def _thumb(L: float, s: float, bones: list[float], alpha: float, gamma: float):
    meta, prox, dist = bones
    rad = _RADIUS["thumb"] * L / 2
    cmc = [_r(0.006 * s), _r(0.034 * s), _r(0.020 * s)]
    joints = [
        _joint("thumb.rotation", {"xyz": cmc, "rpy": [_r(-alpha), 0, 0]}, [0, 1, 0], [-10, 80],
               _knuckle("thumb_cmc", rad * 0.6), effort=3.0),
        _joint("thumb_index.abduction", {}, [-1, 0, 0], [-15, 50],
               {"name": "thumb_metacarpal", "density": DENSITY,
                "collision": [_cap([0, 0, 0.020 * s], [0, 0, meta - rad * 0.4], rad * 1.15)]},
               effort=3.0),
        _joint("thumb.mcp", {"xyz": [0, 0, _r(meta)], "rpy": [0, 0, _r(gamma)]}, [0, 1, 0],
               [0, 60], {"name": "thumb_proximal", "density": DENSITY,
                         "collision": [_cap([0, 0, rad * 0.9], [0, 0, prox - rad * 0.5], rad)]},
               effort=2.5),
        _joint("thumb.ip", {"xyz": [0, 0, _r(prox)]}, [0, 1, 0], [0, 80],
               {"name": "thumb_distal", "density": DENSITY,
                "collision": [_cap([0, 0, rad * 0.5], [0, 0, dist - rad * 0.9], rad * 0.92)]},
               effort=1.5),
    ]
    return {"name": "thumb", "tip": {"link": "thumb_distal", "point": [0, 0, _r(dist)]},
            "joints": joints}


def _postures(s: float = 1.0) -> tuple[dict, dict]:
    """Named poses and per-grasp-type pre-shapes / closed postures (degrees), approach data."""
    def fingers(mcp, pip, dip, names=("index", "middle", "ring", "little"), spread=0.0):
        d = {}
        for f in names:
            d.update({f"{f}.mcp": mcp, f"{f}.pip": pip, f"{f}.dip": dip})
        if spread:
            d.update({"middle_index.abduction": spread, "ring_middle.abduction": spread,
                      "little_ring.abduction": spread})
        return d

    def thumb(rot, abd, mcp, ip):
        return {"thumb.rotation": rot, "thumb_index.abduction": abd, "thumb.mcp": mcp,
                "thumb.ip": ip}

    poses = {
        "zero": {},
        "open": {**thumb(30, 35, 0, 0), **fingers(0, 0, 0, spread=10)},
        "closed": {**thumb(55, 10, 40, 50), **fingers(85, 100, 70), "palm.arch": 15},
    }
    grasps = {
        # hook from below: palm up, straight fingers slide under the handle, then curl up
        "hook": ({**thumb(0, 10, 0, 0), **fingers(0, 0, 0)},
                 {**thumb(0, 10, 0, 0), **fingers(0, 50, 30)}),
        "power": ({**thumb(55, 35, 5, 5), **fingers(15, 15, 10)},
                  {**thumb(60, 25, 30, 30), **fingers(70, 80, 50), "palm.arch": 15}),
        # the thumb starts spread wide (abduction 45) so it clears a tall bottle on the way in
        "cylindrical": ({**thumb(55, 45, 5, 5), **fingers(15, 15, 10)},
                        {**thumb(75, 25, 25, 30), **fingers(55, 75, 45), "palm.arch": 10}),
        # key pinch: curled fingers, the thumb adducts onto the plate against the index's side
        "lateral_pinch": ({**thumb(30, 15, 40, 30), **fingers(60, 80, 40)},
                          {**thumb(30, 0, 40, 30), **fingers(60, 80, 40)}),
        "chuck": ({**thumb(60, 35, 10, 10), **fingers(25, 30, 15, ("index", "middle")),
                   **fingers(70, 90, 60, ("ring", "little"))},
                  {**thumb(65, 25, 25, 20), **fingers(40, 45, 20, ("index", "middle")),
                   **fingers(75, 95, 60, ("ring", "little"))}),
    }
    # where the object sits in the palm frame (m, scaled with the hand), tuned with graspsim trial
    approach = {
        "hook": {"orient": "palm_up", "move": "fingers", "offset": [0.011, 0.0, 0.06],
                 "standoff": 0.08},
        # side approach for the can, from the top for the box and the ball (side: auto), the
        # hand pitched 17 deg; narrow optimum (tilt 16 deg or offset +-2..5 mm loses seeds)
        "power": {"side": "auto", "offset": [0.03, 0.01, 0.02], "tilt": 17.1887},
        "cylindrical": {"offset": [0.035, -0.01, 0.0]},
        "lateral_pinch": {"orient": "spread_thin", "offset": [0.033, 0.037, 0.02]},
    }
    out = {}
    for g in GRASP_TYPES:
        out[g] = {"preshape": grasps[g][0], "closed": grasps[g][1]}
        if g in approach:
            entry = dict(approach[g])
            for key in ("offset", "standoff"):
                if key in entry:
                    entry[key] = ([_r(v * s) for v in entry[key]] if key == "offset"
                                  else _r(entry[key] * s))
            out[g]["approach"] = entry
    return poses, out


def human_hand_data(
    name: str = "human",
    hand_length: float = DEFAULT_HAND_LENGTH,
    bone_lengths: dict[str, list[float]] | None = None,
    alpha_deg: float = DEFAULT_ALPHA_DEG,
    gamma_deg: float = DEFAULT_GAMMA_DEG,
) -> dict:
    """The hand.yaml content (a dict, units deg) of a human hand of the given size."""
    if not (0.08 <= hand_length <= 0.30):
        raise SpecError("human hand", "hand_length", f"expected 0.08..0.30 m, got {hand_length}")
    L = float(hand_length)
    s = L / DEFAULT_HAND_LENGTH
    bones = bone_lengths_for(L)
    for f, values in (bone_lengths or {}).items():
        if f not in bones or len(values) != len(bones[f]) or min(values) <= 0:
            raise SpecError("human hand", f"bone_lengths.{f}",
                            f"expected {len(bones.get(f, ()))} positive lengths (m)")
        bones[f] = [_r(v) for v in values]
    half_t = 0.0125 * s
    mcp = {f: [0.0, _r(_MCP_Y[f] * s), _r(bones[f][0])] for f in _MCP_Y}
    radial_top = min(mcp["index"][2], mcp["middle"][2]) - 0.003 * s
    ulnar_top = min(mcp["ring"][2], mcp["little"][2]) - 0.003 * s
    bottom = 0.006 * s
    palm_box = {"type": "box", "size": [_r(2 * half_t), _r(0.036 * s), _r(radial_top - bottom)],
                "origin": {"xyz": [0, _r(0.018 * s), _r((radial_top + bottom) / 2)]}}
    palm = {"link": "palm", "density": DENSITY, "collision": [palm_box]}
    arch_origin = [0, _r(-0.001 * s), _r(0.02 * s)]
    ulnar_h = ulnar_top - bottom
    extra = [
        _joint("palm.arch", {"xyz": arch_origin}, [0, 0, 1], [0, 30],
               {"name": "palm_ulnar", "density": DENSITY,
                "collision": [{"type": "box",
                               "size": [_r(2 * half_t), _r(0.040 * s), _r(ulnar_h)],
                               "origin": {"xyz": [0, _r(-0.0205 * s),
                                                  _r(ulnar_h / 2 + bottom - arch_origin[2])]}}]},
               effort=3.0),
        _joint("wrist.flexion", {}, [0, -1, 0], [-70, 80], _knuckle("wrist", 0.01 * s),
               effort=10.0, parent="palm"),
        _joint("wrist.abduction", {}, [1, 0, 0], [-30, 20],
               {"name": "forearm", "density": DENSITY,
                "collision": [_cap([0, 0, -0.04 * s], [0, 0, -0.09 * s], 0.024 * s)]},
               effort=10.0),
    ]
    fingers = [_thumb(L, s, bones["thumb"], alpha_deg,
                      gamma_deg)]
    for f in ("index", "middle"):
        fingers.append(_finger(f, L, s, bones[f], "palm", mcp[f]))
    for f in ("ring", "little"):
        base = [mcp[f][0], _r(mcp[f][1] - arch_origin[1]), _r(mcp[f][2] - arch_origin[2])]
        fingers.append(_finger(f, L, s, bones[f], "palm_ulnar", base))
    poses, grasps = _postures(s)
    return {
        "name": name,
        "description": (
            "Parametric human right hand (generated by graspsim.hands.human; rebuild with "
            f"`graspsim hands build human --hand-length {L:g}`). One joint per CyberGlove-22 "
            "channel, named like the channels. Bone lengths: Buchholz et al. 1992 ratios of hand "
            "length unless given explicitly. Thumb offsets alpha (metacarpal abduction offset in "
            "the palm plane) and gamma (proximal-phalanx roll offset) after seed 001; their "
            "defaults are assumptions. Capsule collisions, density 1100 kg/m^3. Palm link at the "
            "wrist centre, z toward the fingers, y toward the thumb, x out of the palm; the "
            "wrist joints move a forearm stub so the palm stays the base."),
        "units": "deg",
        "color": SKIN,
        "human": {"hand_length": _r(L), "alpha_deg": _r(alpha_deg), "gamma_deg": _r(gamma_deg),
                  "bone_lengths": bones},
        "palm": palm,
        "palm_frame": {"xyz": [_r(half_t), _r(0.005 * s), _r(0.06 * s)], "rpy": [0, 0, 0]},
        "approach_axis": [1, 0, 0],
        "joints": extra,
        "fingers": fingers,
        "poses": poses,
        "grasps": grasps,
        "mapping": {  # the glove drives the human hand one-to-one (joints named like channels)
            "source": "cyberglove22",
            "fingers": {f: f for f in ("thumb", "index", "middle", "ring", "little")},
            "joints": {name: {"from": name} for name in CYBERGLOVE22_CHANNELS},
        },
    }


def human_hand_yaml(**params) -> str:
    """hand.yaml text of a human hand (deterministic)."""
    data = human_hand_data(**params)
    names = {j["name"] for j in data["joints"]}
    names |= {j["name"] for f in data["fingers"] for j in f["joints"]}
    assert names == set(CYBERGLOVE22_CHANNELS), sorted(names ^ set(CYBERGLOVE22_CHANNELS))
    header = ("# Human hand spec, GENERATED by graspsim.hands.human (edit the parameters and "
              "rebuild,\n# or edit this file and run `graspsim hands build PATH`). Angles in "
              "degrees, lengths in metres.\n")
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def write_human_model(out_dir: Path, **params) -> Path:
    """Write hand.yaml and hand.urdf of a human hand variant into out_dir; return hand.yaml."""
    from graspsim.hands.loader import load_hand

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    params.setdefault("name", out_dir.name)
    path = out_dir / "hand.yaml"
    path.write_text(human_hand_yaml(**params))
    load_hand(path)  # validates and writes hand.urdf
    return path
