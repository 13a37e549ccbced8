"""Seeded household objects for held-out tests: cans, bottles, boxes, fruit, tools, handles, plates.

Each kind draws its dimensions from an explicit ``numpy.random.Generator`` inside household
ranges (the sizes the shipped objects of each grasp type show, see :data:`GRASP_DIMENSIONS`),
builds clean closed shells (:mod:`graspsim.scene.household_shapes`), z up, resting on z = 0,
and names the grasp types it suits. :mod:`graspsim.scene.scanned` then makes a clean object
look scanned, :mod:`graspsim.scene.household_files` writes it in public formats.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import trimesh

from graspsim.errors import GraspSimError
from graspsim.scene import household_shapes as hs

#: The gripped dimension of each grasp type and its household range (metres): the shipped
#: objects span cans/bottles 60-66 mm (cylindrical), balls/boxes/cans 60-80 mm (power), bars
#: 24 mm with 43-44 mm under them (hook), plates 3-4 mm thick (lateral pinch), pen cap and
#: bead 15-25 mm (chuck); the ranges keep a margin around those (design.md's typical objects).
GRASP_DIMENSIONS: dict[str, tuple[tuple[str, float, float], ...]] = {
    "cylindrical": (("diameter", 0.044, 0.072),),
    "power": (("width", 0.044, 0.095),),
    "hook": (("bar_diameter", 0.016, 0.030), ("clearance", 0.038, 0.052)),
    "lateral_pinch": (("thickness", 0.0025, 0.0055), ("plate_height", 0.025, 0.065)),
    "chuck": (("width", 0.012, 0.030),),
}
MASS_RANGE = (0.020, 0.900)
#: Largest bounding-box extent of any generated object (metres).
MAX_EXTENT = 0.26


@dataclass(frozen=True)
class HouseholdObject:
    """A clean generated object: closed shells (z up, resting on z = 0) and what it is for."""

    name: str
    kind: str
    variant: str
    grasp_types: tuple[str, ...]
    mass: float
    dims: dict[str, float]
    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    max_noise: float = 0.0005  # vertex noise a thin part tolerates (metres)
    description: str = ""

    def trimesh(self) -> trimesh.Trimesh:
        """The shells as one trimesh (a copy)."""
        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)


@dataclass(frozen=True)
class _Drawn:
    variant: str
    shells: list
    mass: float
    dims: dict[str, float]
    description: str
    max_noise: float = 0.0005


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _rings(rng: np.random.Generator, lo: float, hi: float, step: float) -> np.ndarray:
    """Ring heights from lo to hi about ``step`` apart, unevenly spaced (scanned look)."""
    n = max(2, int(round((hi - lo) / step)))
    gaps = rng.uniform(0.5, 1.5, n)
    return lo + (hi - lo) * np.concatenate([[0.0], np.cumsum(gaps) / gaps.sum()])


def _lathe(rng: np.random.Generator, profile: list[tuple[float, float]], sections: int,
           bump=None) -> hs.Shell:
    r, z = np.asarray(profile, float).T
    phase = rng.uniform(-0.4, 0.4, len(r) - 2) * 2 * np.pi / sections
    return hs.lathe(r, z, sections, phase=phase, bump=bump)


def _volume(shells) -> float:
    return float(sum(trimesh.Trimesh(v, f, process=False).volume for v, f in shells))


def _mass(rng: np.random.Generator, shells, density: tuple[float, float]) -> float:
    """Volume x a density drawn from ``density`` (kg/m^3), kept within MASS_RANGE."""
    return float(np.clip(_volume(shells) * _u(rng, *density), *MASS_RANGE))


# ----------------------------------------------------------------------------- kinds


def _can(rng: np.random.Generator) -> _Drawn:
    r, h = _u(rng, 0.024, 0.035), _u(rng, 0.075, 0.16)
    ribs = rng.random() < 0.5
    lid = _u(rng, 0.002, 0.004)
    profile = [(0, 0.003), (0.5 * r, 0.0025), (0.85 * r, 0.0006), (r - 0.003, 0),
               (r - 0.001, 0.001), (r, 0.004)]
    profile += [(r, z) for z in _rings(rng, 0.007, h - 0.007, 0.006)]
    profile += [(r, h - 0.004), (r - 0.0012, h - 0.0018), (r - 0.0006, h), (r - 0.0025, h),
                (r - 0.003, h - lid), (0.55 * r, h - lid), (0, h - lid)]
    amp = _u(rng, 0.01, 0.025) if ribs else 0.0
    pitch = _u(rng, 0.008, 0.014)

    def bump(theta, z):
        band = (z > 0.012) & (z < h - 0.012)
        return 1.0 - amp * band * (0.5 + 0.5 * np.cos(2 * np.pi * z / pitch))

    shell = _lathe(rng, profile, int(rng.integers(40, 72)), bump)
    variant = "soup_can" if h < 0.115 else "food_can"
    return _Drawn(variant, [shell], _u(rng, 0.15, 0.45),
                  {"diameter": 2 * r, "width": 2 * r, "height": h},
                  f"{variant}: {2000 * r:.0f} mm x {1000 * h:.0f} mm, rolled rim"
                  + (", ribbed" if ribs else ""))


def _bottle(rng: np.random.Generator) -> _Drawn:
    r, body = _u(rng, 0.0255, 0.035), _u(rng, 0.09, 0.15)
    shoulder, rn, neck = _u(rng, 0.025, 0.05), _u(rng, 0.011, 0.015), _u(rng, 0.012, 0.025)
    rc, cap = rn + _u(rng, 0.001, 0.003), _u(rng, 0.012, 0.02)
    profile = [(0, 0.003), (0.6 * r, 0.0012), (0.9 * r, 0), (r, 0.005)]
    profile += [(r, z) for z in _rings(rng, 0.009, body, 0.008)]
    t = np.linspace(0, 1, 10)[1:]
    profile += [(rn + (r - rn) * (0.5 + 0.5 * np.cos(np.pi * s)), body + shoulder * s) for s in t]
    top_neck = body + shoulder + neck
    profile += [(rn, z) for z in np.linspace(body + shoulder, top_neck, 4)[1:]]
    top = top_neck + cap
    profile += [(rc, top_neck), (rc, top_neck + 0.3 * cap), (rc, top - 0.0015),
                (rc - 0.0015, top), (0, top)]
    shell = _lathe(rng, profile, int(rng.integers(36, 64)))
    return _Drawn("bottle", [shell], _mass(rng, [shell], (550.0, 1000.0)),
                  {"diameter": 2 * r, "width": 2 * r, "height": top},
                  f"bottle: {2000 * r:.0f} mm x {1000 * top:.0f} mm, neck {2000 * rn:.0f} mm")


def _box(rng: np.random.Generator) -> _Drawn:
    size = [_u(rng, 0.05, 0.095), _u(rng, 0.045, 0.085), _u(rng, 0.035, 0.095)]
    edge = _u(rng, 0.002, 0.008)
    shell = hs.shift(hs.rounded_box(size, edge, 4), (0, 0, size[2] / 2))
    variant = "soap_bar" if size[2] < 0.045 else "carton"
    return _Drawn(variant, [shell], _u(rng, 0.08, 0.4),
                  {"width": min(size[:2]), "length": max(size[:2]), "height": size[2]},
                  f"{variant}: {' x '.join(f'{1000 * s:.0f}' for s in size)} mm, "
                  f"edges rounded {1000 * edge:.0f} mm")


def _lumps(rng: np.random.Generator, count: int, amplitude: float, width: float):
    centres = rng.normal(size=(count, 3))
    centres /= np.linalg.norm(centres, axis=1, keepdims=True)
    amps = rng.uniform(-amplitude, amplitude, count)

    def lumps(u: np.ndarray) -> np.ndarray:
        d2 = ((u[:, None, :] - centres[None]) ** 2).sum(-1)
        return 1.0 + (amps[None] * np.exp(-d2 / width ** 2)).sum(-1)

    return lumps


_Z = np.array([[0.0, 0.0, 1.0]])


def _seated(radius_of, depth: float):
    """A star surface cut flat at z = -depth: where a scanned round thing sat on the turntable."""
    return lambda u: np.minimum(radius_of(u), depth / np.maximum(-u[:, 2], 1e-6))


def _ellipsoid_radius(a: float, b: float, c: float):
    return lambda u: 1.0 / np.sqrt((u[:, 0] / a) ** 2 + (u[:, 1] / b) ** 2 + (u[:, 2] / c) ** 2)


def _fruit(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["apple", "orange", "lemon"]))
    lumps = _lumps(rng, 8, 0.025, 0.5)
    if variant == "lemon":
        a, b = _u(rng, 0.035, 0.043), _u(rng, 0.026, 0.031)
        base = _ellipsoid_radius(a, b, b * _u(rng, 0.95, 1.0))
        tips = lambda u: 1.0 + 0.1 * np.exp(-(1.0 - np.abs(u[:, 0])) ** 2 / 0.004)  # noqa: E731
        radius_of = lambda u: base(u) * tips(u) * lumps(u)  # noqa: E731
    else:
        a = _u(rng, 0.033, 0.043)
        squat = _u(rng, 0.86, 0.95) if variant == "apple" else _u(rng, 0.93, 1.0)
        base = _ellipsoid_radius(a, a * _u(rng, 0.96, 1.0), a * squat)
        pores = _lumps(rng, 40, 0.006, 0.12) if variant == "orange" else (lambda u: 1.0)
        depth = 0.14 if variant == "apple" else 0.03

        def radius_of(u):
            dimple = 1.0 - depth * np.exp(-(1.0 - u[:, 2]) ** 2 / 0.01) \
                - 0.5 * depth * np.exp(-(1.0 + u[:, 2]) ** 2 / 0.01)
            return base(u) * lumps(u) * pores(u) * dimple
    v, f = hs.star_surface(_seated(radius_of, _u(rng, 0.88, 0.94) * float(base(-_Z)[0])), 4)
    v = v - [0, 0, v[:, 2].min()]
    extents = v.max(axis=0) - v.min(axis=0)
    shell = (v, f)
    return _Drawn(variant, [shell], _mass(rng, [shell], (800.0, 950.0)),
                  {"width": float(min(extents[:2])), "height": float(extents[2])},
                  f"{variant}: {' x '.join(f'{1000 * e:.0f}' for e in extents)} mm")


def _u_handle(x0: float, x1: float, z_base: float, z_bar: float, bend: float,
              count: int = 9) -> np.ndarray:
    """Centreline of a U-shaped handle in the (x, z) plane: up, over at z_bar, down (y = 0)."""
    left = hs.arc((x0 + bend, z_bar - bend), np.pi, np.pi / 2, bend, count)
    right = hs.arc((x1 - bend, z_bar - bend), np.pi / 2, 0.0, bend, count)
    legs = np.linspace(z_base, z_bar - bend, 5)[:-1]
    bar = np.linspace(x0 + bend, x1 - bend, 7)[1:-1]
    pts = ([(x0, z) for z in legs] + list(map(tuple, left)) + [(x, z_bar) for x in bar]
           + list(map(tuple, right)) + [(x1, z) for z in legs[::-1]])
    return np.asarray([(x, 0.0, z) for x, z in pts])


def _handle_parts(rng: np.random.Generator, base_top: float, span: float):
    r, clear = _u(rng, 0.009, 0.0135), _u(rng, 0.040, 0.050)
    z_bar = base_top + clear + r
    path = _u_handle(-span / 2, span / 2, base_top - 0.001, z_bar, _u(rng, 0.012, 0.018))
    shell = hs.tube(path, r, int(rng.integers(14, 24)))
    return shell, {"bar_diameter": 2 * r, "clearance": clear, "span": span}


def _tool_hook(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["caddy", "paint_tin"]))
    if variant == "caddy":
        size = [_u(rng, 0.12, 0.16), _u(rng, 0.06, 0.085), _u(rng, 0.04, 0.07)]
        body = hs.shift(hs.rounded_box(size, _u(rng, 0.004, 0.01), 4), (0, 0, size[2] / 2))
        top, span = size[2], min(size[0] - 0.03, _u(rng, 0.09, 0.12))
    else:
        r, top = _u(rng, 0.055, 0.065), _u(rng, 0.06, 0.09)
        profile = [(0, 0.002), (0.7 * r, 0.001), (r - 0.003, 0), (r, 0.003)]
        profile += [(r, z) for z in _rings(rng, 0.007, top - 0.006, 0.01)]
        profile += [(r, top - 0.002), (r - 0.002, top), (0.6 * r, top), (0, top)]
        body = _lathe(rng, profile, int(rng.integers(48, 80)))
        span = min(2 * r - 0.012, _u(rng, 0.09, 0.11))
    handle, dims = _handle_parts(rng, top, span)
    shells = [body, handle]
    return _Drawn(variant, shells, _u(rng, 0.3, 0.9), dims,
                  f"{variant} with a carry handle: bar {1000 * dims['bar_diameter']:.0f} mm, "
                  f"{1000 * dims['clearance']:.0f} mm under it")


def _bar_handle(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["drawer_pull", "bag_handle"]))
    span = _u(rng, 0.095, 0.125)
    if variant == "drawer_pull":
        foot = [_u(rng, 0.026, 0.034), _u(rng, 0.05, 0.07), _u(rng, 0.008, 0.012)]
        base = [hs.shift(hs.rounded_box(foot, 0.003, 3), (x, 0, foot[2] / 2))
                for x in (-span / 2, span / 2)]
        top = foot[2]
    else:
        plate = [span + _u(rng, 0.025, 0.04), _u(rng, 0.045, 0.06), _u(rng, 0.006, 0.01)]
        base = [hs.shift(hs.rounded_box(plate, 0.0025, 4), (0, 0, plate[2] / 2))]
        top = plate[2]
    handle, dims = _handle_parts(rng, top, span)
    shells = [*base, handle]
    return _Drawn(variant, shells, _u(rng, 0.12, 0.4), dims,
                  f"{variant}: {1000 * span:.0f} mm span, bar {1000 * dims['bar_diameter']:.0f}"
                  f" mm, {1000 * dims['clearance']:.0f} mm under it")


def _mallet(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["rubber_mallet", "wooden_mallet"]))
    length = _u(rng, 0.08, 0.11)
    if variant == "rubber_mallet":
        rh = _u(rng, 0.026, 0.035)
        profile = [(0, 0), (0.7 * rh, 0), (rh - 0.003, 0.0008), (rh, 0.004)]
        profile += [(rh, z) for z in _rings(rng, 0.008, length - 0.008, 0.008)]
        profile += [(rh, length - 0.004), (rh - 0.003, length - 0.0008), (0.7 * rh, length),
                    (0, length)]
        head = _lathe(rng, profile, int(rng.integers(36, 60)))
        head = hs.rotate(hs.shift(head, (0, 0, -length / 2)),
                         np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]))
        width = 2 * rh
    else:
        width = _u(rng, 0.046, 0.06)
        head = hs.rounded_box([width, length, width], _u(rng, 0.003, 0.008), 4)
    head = hs.shift(head, (0, 0, width / 2))
    rs, reach = _u(rng, 0.011, 0.014), _u(rng, 0.11, 0.15)
    x = np.linspace(width / 2 - 0.004, width / 2 + reach, 6)
    z = width / 2 + (rs - width / 2) * (x - x[0]) / (x[-1] - x[0])
    handle = hs.tube(np.column_stack([x, np.zeros_like(x), z]), rs, int(rng.integers(14, 22)))
    shells = [head, handle]
    return _Drawn(variant, shells, _u(rng, 0.25, 0.6),
                  {"width": width, "handle_diameter": 2 * rs},
                  f"{variant} lying on the table: head {1000 * width:.0f} x "
                  f"{1000 * length:.0f} mm, handle {1000 * reach:.0f} mm")


def _stand_foot(rng: np.random.Generator, width: float) -> tuple[hs.Shell, float]:
    foot = [width, _u(rng, 0.022, 0.032), _u(rng, 0.008, 0.012)]
    return hs.shift(hs.rounded_box(foot, 0.0025, 4), (0, 0, foot[2] / 2)), foot[2]


def _rounded_rectangle(w: float, h: float, corner: float, z0: float) -> np.ndarray:
    pts = []
    for cx, cz, a0 in ((w / 2 - corner, z0 + corner, -np.pi / 2),
                       (w / 2 - corner, z0 + h - corner, 0.0),
                       (-w / 2 + corner, z0 + h - corner, np.pi / 2),
                       (-w / 2 + corner, z0 + corner, np.pi)):
        pts.append(hs.arc((cx, cz), a0, a0 + np.pi / 2, corner, 5))
    return np.vstack(pts)


def _plate_shell(outline: np.ndarray, thickness: float) -> hs.Shell:
    v, f = hs.plate(outline, thickness)
    return trimesh.remesh.subdivide_to_size(v, f, max(3 * thickness, 0.006))


def _card(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["card_holder", "photo_stand"]))
    w, h, t = _u(rng, 0.05, 0.09), _u(rng, 0.035, 0.06), _u(rng, 0.0028, 0.005)
    foot, top = _stand_foot(rng, w + _u(rng, 0.006, 0.014))
    outline = _rounded_rectangle(w, h + 0.0015, _u(rng, 0.002, 0.004), top - 0.0015)
    shells = [foot, _plate_shell(outline, t)]
    return _Drawn(variant, shells, _u(rng, 0.03, 0.09),
                  {"thickness": t, "plate_height": h, "plate_width": w},
                  f"{variant}: {1000 * w:.0f} x {1000 * h:.0f} x {1000 * t:.1f} mm plate "
                  "standing in a foot", max_noise=t / 12)


def _key(rng: np.random.Generator) -> _Drawn:
    wb, blade, t = _u(rng, 0.008, 0.014), _u(rng, 0.022, 0.035), _u(rng, 0.0026, 0.0036)
    rb = _u(rng, 0.011, 0.016)
    foot, top = _stand_foot(rng, _u(rng, 0.03, 0.04))
    z0, zj = top - 0.0015, top + blade
    teeth = int(rng.integers(3, 6))
    edge = [(wb / 2, z0)]
    for k in range(teeth):  # notches cut into the right edge of the blade
        za = z0 + 0.004 + (blade - 0.006) * k / teeth
        depth = _u(rng, 0.001, 0.0022)
        edge += [(wb / 2, za), (wb / 2 - depth, za + 0.0015), (wb / 2, za + 0.003)]
    zc = zj + np.sqrt(rb ** 2 - (wb / 2) ** 2)
    start = np.arctan2(zj - zc, wb / 2)
    bow = hs.arc((0.0, zc), start, np.pi - start, rb, 24)
    outline = np.vstack([[(-wb / 2, z0)], edge, bow, [(-wb / 2, zj - 0.002)]])
    shells = [foot, _plate_shell(outline, t)]
    height = float(zc + rb - top)
    return _Drawn("key_stand", shells, _u(rng, 0.02, 0.05),
                  {"thickness": t, "plate_height": height, "bow_diameter": 2 * rb},
                  f"key standing in a foot: {1000 * t:.1f} mm thick, bow {2000 * rb:.0f} mm, "
                  f"{teeth} notches", max_noise=t / 12)


def _pen_cap(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["pen_cap", "marker_cap"]))
    r = _u(rng, 0.006, 0.0085) if variant == "pen_cap" else _u(rng, 0.0088, 0.011)
    h = _u(rng, 0.04, 0.06)
    taper = _u(rng, 0.9, 0.97)
    profile = [(0, 0.0006), (0.8 * r, 0), (r, 0.001)]
    profile += [(r + (taper - 1) * r * z / h, z) for z in _rings(rng, 0.004, h - r, 0.004)]
    profile += [(taper * r * np.cos(a), h - taper * r + taper * r * np.sin(a))
                for a in np.linspace(0, np.pi / 2, 6)[1:-1]] + [(0, h)]
    body = _lathe(rng, profile, int(rng.integers(24, 40)))
    length = _u(rng, 0.022, 0.032)
    clip = hs.shift(hs.rounded_box([0.0016, _u(rng, 0.003, 0.0042), length], 0.0006, 3),
                    (taper * r + 0.0005, 0, h - r - 0.001 - length / 2))
    shells = [body, clip]
    return _Drawn(variant, shells, _u(rng, 0.02, 0.03), {"width": 2 * r, "height": h},
                  f"{variant} standing on its open end: {2000 * r:.0f} x {1000 * h:.0f} mm, "
                  "with a clip", max_noise=0.0003)


def _small_sphere(rng: np.random.Generator) -> _Drawn:
    variant = str(rng.choice(["marble", "steel_ball", "glass_bead"]))
    r = {"marble": (0.012, 0.0145), "steel_ball": (0.0085, 0.011),
         "glass_bead": (0.0095, 0.0125)}[variant]
    a = _u(rng, *r)
    squash = 1.0 if variant != "glass_bead" else _u(rng, 0.8, 0.9)
    lumps = _lumps(rng, 6, 0.01 if variant == "glass_bead" else 0.003, 0.6)
    base = _ellipsoid_radius(a, a, a * squash)
    seat = _u(rng, 0.92, 0.96) * a * squash
    v, f = hs.star_surface(_seated(lambda u: base(u) * lumps(u), seat), 3)
    shell = (v - [0, 0, v[:, 2].min()], f)
    density = {"marble": (2500.0, 2700.0), "steel_ball": (7700.0, 7900.0),
               "glass_bead": (2400.0, 2600.0)}[variant]
    return _Drawn(variant, [shell], _mass(rng, [shell], density), {"width": 2 * a},
                  f"{variant}: {2000 * a:.0f} mm")


#: Kind -> (builder, grasp types it suits). The order is the order a set cycles through.
KINDS: dict[str, tuple[Callable[[np.random.Generator], _Drawn], tuple[str, ...]]] = {
    "can": (_can, ("cylindrical", "power")),
    "bottle": (_bottle, ("cylindrical", "power")),
    "box": (_box, ("power",)),
    "fruit": (_fruit, ("power",)),
    "tool_hook": (_tool_hook, ("hook",)),
    "mallet": (_mallet, ("power",)),
    "bar_handle": (_bar_handle, ("hook",)),
    "card": (_card, ("lateral_pinch",)),
    "key": (_key, ("lateral_pinch",)),
    "pen_cap": (_pen_cap, ("chuck",)),
    "small_sphere": (_small_sphere, ("chuck",)),
}


def make_object(kind: str, rng: np.random.Generator, name: str | None = None) -> HouseholdObject:
    """One clean object of ``kind`` (a key of :data:`KINDS`), its dimensions drawn from rng."""
    if kind not in KINDS:
        raise GraspSimError(f"unknown household kind {kind!r} (known: {', '.join(KINDS)})")
    build, types = KINDS[kind]
    drawn = build(rng)
    vertices, faces = hs.concatenate(drawn.shells)
    vertices = vertices - [0.0, 0.0, vertices[:, 2].min()]  # resting on z = 0
    return HouseholdObject(name or drawn.variant, kind, drawn.variant, types,
                           round(drawn.mass, 4), {k: float(v) for k, v in drawn.dims.items()},
                           vertices, faces, drawn.max_noise, drawn.description)


def household_set(rng: np.random.Generator, count: int,
                  kinds: tuple[str, ...] | None = None,
                  prefix: str = "") -> list[HouseholdObject]:
    """``count`` objects cycling through ``kinds`` (default all), named PREFIXVARIANT_NN."""
    kinds = tuple(kinds or KINDS)
    out = []
    for i in range(count):
        obj = make_object(kinds[i % len(kinds)], rng)
        out.append(HouseholdObject(f"{prefix}{obj.variant}_{i:02d}", obj.kind, obj.variant,
                                   obj.grasp_types, obj.mass, obj.dims, obj.vertices,
                                   obj.faces, obj.max_noise, obj.description))
    return out
