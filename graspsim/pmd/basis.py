"""Principal Motion Directions (seed 000): a hand's PMD basis as data, and projection into it.

A basis holds, over the hand's independent joints, the origin h̄ (the per-joint mode of the
fitted data, or the mean), the PMDs E (rows, orthonormal, by decreasing variance), the
variances, the spread of the fitted data's coordinates and the 90 % workspace box per m.
Coordinates follow Eq. (2): q = E⁻¹(h − h̄) = Eᵀ-rows · (h − h̄) (E is orthonormal).

Stored as ``basis.npz`` (arrays, no pickle) + ``manifest.json`` (everything else), both
validated on load with errors naming the file and the field.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspsim.errors import SpecError

FORMAT_TAG = "graspsim-pmd-basis 1"
MANIFEST = "manifest.json"
ARRAYS = "basis.npz"
#: Arrays of basis.npz: name -> shape in terms of J (joints), B (histogram bins), n (samples).
ARRAY_SHAPES = {
    "origin": ("J",), "mean": ("J",), "components": ("J", "J"), "variances": ("J",),
    "score_mean": ("J",), "score_std": ("J",), "box_k": ("J",),
    "hist_counts": ("J", "B"), "hist_edges": ("J", "B+1"),
    "samples": ("n", "J"), "sample_groups": ("n",),
}


@dataclass
class PmdBasis:
    """A fitted PMD basis of one hand (radians; arrays over ``joint_names``)."""

    hand: str
    joint_names: tuple[str, ...]
    origin: np.ndarray
    mean: np.ndarray
    components: np.ndarray  # (J, J): row k is PMD k+1
    variances: np.ndarray
    score_mean: np.ndarray  # mean of the fitted samples' coordinates q
    score_std: np.ndarray
    box_k: np.ndarray  # box_k[m-1]: multiple of score_std whose box holds `coverage` in m-PMD
    lower: np.ndarray = field(default_factory=lambda: np.zeros(0))  # joint limits
    upper: np.ndarray = field(default_factory=lambda: np.zeros(0))
    origin_kind: str = "mode"
    coverage: float = 0.9
    sample_count: int = 0
    samples_read: int = 0
    out_of_limits: dict[str, int] = field(default_factory=dict)
    protocol: dict = field(default_factory=dict)
    sources: list[str] = field(default_factory=list)
    source_hash: str = ""
    hist_counts: np.ndarray | None = None
    hist_edges: np.ndarray | None = None
    samples: np.ndarray | None = None  # the fitted in-limit configurations (float32)
    sample_groups: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def dim(self) -> int:
        """Number of joints J (= number of PMDs)."""
        return len(self.joint_names)

    def explained(self) -> np.ndarray:
        """Fraction of the total variance per PMD."""
        total = float(self.variances.sum())
        return self.variances / total if total > 0 else np.zeros_like(self.variances)

    def _m(self, m: int) -> int:
        if not 1 <= m <= self.dim:
            raise ValueError(f"m must be 1..{self.dim}, got {m}")
        return m

    def project(self, h: np.ndarray, m: int) -> np.ndarray:
        """Coordinates q (..., m) of configurations h (..., J) in the m-PMD space (Eq. 2)."""
        return (np.asarray(h, dtype=float) - self.origin) @ self.components[:self._m(m)].T

    def reconstruct(self, q: np.ndarray) -> np.ndarray:
        """Configurations h (..., J) from m-PMD coordinates q (..., m)."""
        q = np.asarray(q, dtype=float)
        return self.origin + q @ self.components[:self._m(q.shape[-1])]

    def box(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        """The workspace box of the m-PMD space: (low, high) coordinates, ``coverage`` of data."""
        m = self._m(m)
        half = self.box_k[m - 1] * self.score_std[:m]
        return self.score_mean[:m] - half, self.score_mean[:m] + half

    def projector(self, m: int, clip_to_box: bool = False,
                  clip_to_limits: bool = False) -> Projector:
        """A fast one-posture projector h → m-PMD → h (optionally clipped to box and limits)."""
        lo, hi = self.box(m) if clip_to_box else (None, None)
        limits = clip_to_limits and len(self.lower) == self.dim
        return Projector(self.origin.copy(), self.components[:self._m(m)], lo, hi,
                         self.lower if limits else None, self.upper if limits else None)

    # -- storage ----------------------------------------------------------------------------
    def save(self, folder: str | Path, force: bool = False) -> Path:
        """Write ``basis.npz`` + ``manifest.json`` into ``folder`` (refuses to overwrite)."""
        folder = Path(folder)
        for name in (MANIFEST, ARRAYS):
            if (folder / name).exists() and not force:
                raise SpecError(folder / name, None, "exists; use --force to overwrite")
        folder.mkdir(parents=True, exist_ok=True)
        arrays = {k: np.asarray(getattr(self, k), dtype=float) for k in
                  ("origin", "mean", "components", "variances", "score_mean", "score_std",
                   "box_k")}
        for k in ("hist_counts", "hist_edges"):
            if getattr(self, k) is not None:
                arrays[k] = np.asarray(getattr(self, k), dtype=float)
        if self.samples is not None:
            arrays["samples"] = np.asarray(self.samples, dtype=np.float32)
            arrays["sample_groups"] = np.asarray(self.sample_groups, dtype=np.int16)
        from graspsim.safety import atomic_output

        with atomic_output(folder / ARRAYS) as tmp:
            np.savez_compressed(tmp, **arrays)
        manifest = {
            "format": FORMAT_TAG, "hand": self.hand, "joint_names": list(self.joint_names),
            "origin_kind": self.origin_kind, "coverage": self.coverage,
            "sample_count": int(self.sample_count), "samples_read": int(self.samples_read),
            "out_of_limits": {k: int(v) for k, v in self.out_of_limits.items()},
            "protocol": self.protocol, "sources": list(self.sources),
            "source_hash": self.source_hash,
            "explained_variance": [round(float(x), 6) for x in self.explained()],
            "origin": [round(float(x), 6) for x in self.origin],
            "components": [[round(float(x), 6) for x in row] for row in self.components],
            "variances": [float(x) for x in self.variances],
            "lower": [float(x) for x in self.lower], "upper": [float(x) for x in self.upper],
            "arrays": ARRAYS, **({"extra": self.extra} if self.extra else {}),
        }
        (folder / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")
        return folder


class Projector:
    """h → clip(E_m (h − h̄)) → h̄ + E_mᵀ q, precomputed for one posture at a time.

    Joint limits are applied only when given (a hand's ``expand`` clips them downstream).
    """

    __slots__ = ("origin", "rows", "lo", "hi", "joint_lo", "joint_hi", "_bias")

    def __init__(self, origin: np.ndarray, rows: np.ndarray, lo: np.ndarray | None = None,
                 hi: np.ndarray | None = None, joint_lo: np.ndarray | None = None,
                 joint_hi: np.ndarray | None = None):
        self.origin, self.rows = np.asarray(origin, float), np.ascontiguousarray(rows, float)
        self.lo, self.hi, self.joint_lo, self.joint_hi = lo, hi, joint_lo, joint_hi
        self._bias = self.rows @ self.origin

    def coordinates(self, h: np.ndarray) -> np.ndarray:
        """m-PMD coordinates of one configuration (clipped to the box when it has one)."""
        q = self.rows @ h
        q -= self._bias
        if self.lo is not None:
            np.maximum(q, self.lo, out=q)
            np.minimum(q, self.hi, out=q)
        return q

    def __call__(self, h: np.ndarray) -> np.ndarray:
        """The configuration's image in the m-PMD space, back in joint space."""
        h2 = self.coordinates(h) @ self.rows
        h2 += self.origin
        if self.joint_lo is not None:
            np.maximum(h2, self.joint_lo, out=h2)
            np.minimum(h2, self.joint_hi, out=h2)
        return h2


def _field(manifest: dict, key: str, kind, path: Path):
    if key not in manifest:
        raise SpecError(path, key, "missing")
    value = manifest[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise SpecError(path, key, f"expected {getattr(kind, '__name__', kind)}, "
                                   f"got {type(value).__name__}")
    return value


def load_basis(folder: str | Path) -> PmdBasis:
    """Read and validate a basis folder (or its manifest.json)."""
    folder = Path(folder)
    if folder.name == MANIFEST:
        folder = folder.parent
    mpath, apath = folder / MANIFEST, folder / ARRAYS
    try:
        manifest = json.loads(mpath.read_text())
    except OSError as exc:
        raise SpecError(mpath, None, f"cannot read PMD basis manifest: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise SpecError(mpath, f"line {exc.lineno}", f"not JSON: {exc.msg}") from None
    if not isinstance(manifest, dict):
        raise SpecError(mpath, None, "expected a JSON object")
    if manifest.get("format") != FORMAT_TAG:
        raise SpecError(mpath, "format", f"expected {FORMAT_TAG!r}, got {manifest.get('format')!r}")
    hand = _field(manifest, "hand", str, mpath)
    names = _field(manifest, "joint_names", list, mpath)
    if not names or not all(isinstance(n, str) for n in names) or len(set(names)) != len(names):
        raise SpecError(mpath, "joint_names", "expected distinct joint name strings")
    origin_kind = _field(manifest, "origin_kind", str, mpath)
    if origin_kind not in ("mode", "mean"):
        raise SpecError(mpath, "origin_kind", f"expected mode or mean, got {origin_kind!r}")
    coverage = _field(manifest, "coverage", (int, float), mpath)
    if not 0 < coverage <= 1:
        raise SpecError(mpath, "coverage", f"expected a fraction in (0, 1], got {coverage}")
    count = _field(manifest, "sample_count", int, mpath)
    out_lim = _field(manifest, "out_of_limits", dict, mpath)
    protocol = _field(manifest, "protocol", dict, mpath)
    sources = _field(manifest, "sources", list, mpath)
    source_hash = _field(manifest, "source_hash", str, mpath)
    j = len(names)
    try:
        with np.load(apath, allow_pickle=False) as data:
            arrays = {k: np.array(data[k]) for k in data.files}
    except FileNotFoundError:
        raise SpecError(apath, None, "missing (the basis arrays)") from None
    except (OSError, ValueError) as exc:
        raise SpecError(apath, None, f"not a PMD basis .npz: {exc}") from None
    bins = arrays["hist_counts"].shape[-1] if "hist_counts" in arrays else 0
    n = arrays["samples"].shape[0] if "samples" in arrays else 0
    dims = {"J": j, "B": bins, "B+1": bins + 1, "n": n}
    optional = {"hist_counts", "hist_edges", "samples", "sample_groups"}
    for key, shape in ARRAY_SHAPES.items():
        if key not in arrays:
            if key in optional:
                continue
            raise SpecError(apath, key, "missing array")
        want = tuple(dims[s] for s in shape)
        if arrays[key].shape != want:
            raise SpecError(apath, key, f"expected shape {want} (from {len(names)} joint names "
                                        f"in {MANIFEST}), got {arrays[key].shape}")
        if not np.all(np.isfinite(arrays[key])):
            raise SpecError(apath, key, "contains NaN or infinite values")
    e = arrays["components"]
    if not np.allclose(e @ e.T, np.eye(j), atol=1e-6):
        raise SpecError(apath, "components", "rows are not orthonormal")
    if np.any(arrays["variances"] < -1e-12) or np.any(np.diff(arrays["variances"]) > 1e-12):
        raise SpecError(apath, "variances", "expected non-negative, decreasing values")
    if count < 1:
        raise SpecError(mpath, "sample_count", f"expected >= 1, got {count}")
    lower = np.array(manifest.get("lower", []), dtype=float)
    upper = np.array(manifest.get("upper", []), dtype=float)
    if lower.shape not in ((0,), (j,)) or upper.shape != lower.shape:
        raise SpecError(mpath, "lower", f"expected {j} joint limits (lower and upper)")
    return PmdBasis(
        hand, tuple(names), arrays["origin"], arrays["mean"], e, arrays["variances"],
        arrays["score_mean"], arrays["score_std"], arrays["box_k"], lower, upper, origin_kind,
        float(coverage), count, int(manifest.get("samples_read", count)),
        {str(k): int(v) for k, v in out_lim.items()}, protocol, [str(s) for s in sources],
        source_hash, arrays.get("hist_counts"), arrays.get("hist_edges"),
        arrays.get("samples"), arrays.get("sample_groups"), dict(manifest.get("extra", {})))


def line_angle_deg(u: np.ndarray, v: np.ndarray) -> float:
    """Angle between two undirected lines (0..90 degrees)."""
    c = abs(float(np.dot(u, v))) / (float(np.linalg.norm(u) * np.linalg.norm(v)) or 1.0)
    return math.degrees(math.acos(min(1.0, c)))
