"""Fitting a PMD basis (seed 000 §II.C–D): glove samples → the hand's direct mapping → clip
out-of-limit joints onto the limits (``limits="clip"``, as the hand is driven; or keep only
in-limit configurations, ``"drop"``) → per-joint histograms and mode → PCA by numpy SVD → 90 % box.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import RecordingError, SpecError
from graspsim.mapping.joints import JointMapping
from graspsim.pmd.basis import PmdBasis

#: Histogram bin width (deg) used for the per-joint mode (the seed's "most frequent" value).
MODE_BIN_DEG = 2.0
LIMIT_TOL = 1e-9


@dataclass(frozen=True)
class GloveSamples:
    """Calibrated glove samples (rad) over the mapping's source channels, with group ids."""

    human: np.ndarray  # (n, len(channels))
    groups: np.ndarray  # (n,) Table I ids, 0 when unknown
    channels: tuple[str, ...]
    sources: tuple[str, ...]
    source_hash: str
    protocol: dict


def session_files(paths: list[str | Path]) -> list[Path]:
    """The recordings of sessions: CSV/NPZ files given directly, or found under folders."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(q for q in p.rglob("*") if q.suffix in (".csv", ".npz")
                           and q.name != "calibration.csv")
            if not found:
                raise RecordingError(f"{p}: no recordings (*.csv, *.npz) in this folder")
            files += found
        elif p.is_file():
            files.append(p)
        else:
            raise RecordingError(f"{p}: no such session folder or recording")
    return files


def _calibrated(rec, calibration):
    from graspsim.glove.calibration import Calibration

    if rec.units == "rad":
        return rec.values
    if rec.units == "deg":
        return np.deg2rad(rec.values)
    cal_path = Path(calibration) if calibration else Path(rec.source).parent / "calibration.yaml"
    if not cal_path.is_file():
        raise RecordingError(f"{rec.source}: raw values need a calibration ({cal_path} not "
                             "found; give --calibration)")
    return Calibration.load(cal_path).apply(rec.values, rec.channels)


def load_samples(paths: list[str | Path], channels: tuple[str, ...],
                 calibration: str | Path | None = None) -> GloveSamples:
    """Read session recordings, calibrate them and order their values as ``channels``."""
    from graspsim.glove.recording_io import read_recording

    files = session_files(paths)
    digest = hashlib.sha256()
    parts, groups, protocol = [], [], {}
    for f in files:
        digest.update(f.name.encode() + b"\0" + f.read_bytes())
        rec = read_recording(f)
        missing = [c for c in channels if c not in rec.channels]
        if missing:
            raise RecordingError(f"{f}: channels {', '.join(missing)} are missing (the hand's "
                                 "mapping reads them)")
        values = _calibrated(rec, calibration)
        idx = [rec.channels.index(c) for c in channels]
        parts.append(values[:, idx])
        gid = rec.meta.get("pmd_group", 0)
        if isinstance(gid, bool) or not isinstance(gid, int) or not 0 <= gid <= 17:
            raise RecordingError(f"{f}: header pmd_group must be a Table I id 1..17, got {gid!r}")
        groups.append(np.full(len(rec), gid, dtype=int))
        for key in ("alpha", "N", "scale", "thin_deg"):
            if f"pmd_{key}" in rec.meta:
                try:
                    value = float(rec.meta[f"pmd_{key}"])
                except (TypeError, ValueError):
                    raise RecordingError(f"{f}: header pmd_{key} is not a number: "
                                         f"{rec.meta[f'pmd_{key}']!r}") from None
                protocol.setdefault(key, value)
    human = np.vstack(parts) if parts else np.zeros((0, len(channels)))
    if len(human) == 0:
        raise RecordingError(f"{files[0] if files else paths}: no samples")
    return GloveSamples(human, np.concatenate(groups), tuple(channels),
                        tuple(str(f) for f in files), digest.hexdigest(), protocol)


def map_unclipped(mapping: JointMapping, human: np.ndarray) -> np.ndarray:
    """Independent robot joints from human angles, before any clipping to joint limits."""
    return np.asarray(human, dtype=float) @ mapping.matrix.T + mapping.offset


def independent_limits(mapping: JointMapping) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits of the hand's independent joints."""
    hand = mapping.hand
    idx = [hand.joint_names.index(n) for n in hand.independent_joints]
    return hand.lower[idx], hand.upper[idx]


def in_limits(h: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows entirely in limits, per-joint out-of-limit mask)."""
    out = (h < lower - LIMIT_TOL) | (h > upper + LIMIT_TOL)
    return ~out.any(axis=1), out


def histograms(h: np.ndarray, lower: np.ndarray, upper: np.ndarray,
               bin_deg: float = MODE_BIN_DEG, margin_deg: float = 40.0
               ) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint histograms (J, B) and edges (J, B+1) over limits ± margin (out-of-limit too).

    Edges sit at the limits (the lower limit is an edge; bins are ``bin_deg`` wide).
    """
    w, pad = np.deg2rad(bin_deg), np.deg2rad(margin_deg)
    n_bins = int(np.ceil((np.max(upper - lower) + 2 * pad) / w))
    counts = np.zeros((h.shape[1], n_bins))
    edges = np.zeros((h.shape[1], n_bins + 1))
    for j in range(h.shape[1]):
        start = lower[j] - np.ceil(pad / w) * w
        edges[j] = start + w * np.arange(n_bins + 1)
        counts[j], _ = np.histogram(np.clip(h[:, j], edges[j, 0], edges[j, -1]), edges[j])
    return counts, edges


def mode_origin(h: np.ndarray, bin_deg: float = MODE_BIN_DEG) -> np.ndarray:
    """Per-joint mode: the centre of the fullest ``bin_deg`` bin (a constant joint: its value)."""
    w = np.deg2rad(bin_deg)
    out = np.zeros(h.shape[1])
    for j in range(h.shape[1]):
        col = h[:, j]
        lo, hi = float(col.min()), float(col.max())
        if hi - lo < 1e-12:
            out[j] = lo
            continue
        n = max(1, int(np.ceil((hi - lo) / w)))
        counts, edges = np.histogram(col, bins=n, range=(lo, lo + n * w))
        k = int(np.argmax(counts))
        out[j] = 0.5 * (edges[k] + edges[k + 1])
    return out


def pca(h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean, components (rows, by decreasing variance, sign-fixed) and variances of h."""
    mean = h.mean(axis=0)
    _, s, vt = np.linalg.svd(h - mean, full_matrices=False)  # needs n >= J
    var = np.zeros(h.shape[1])
    var[:len(s)] = s**2 / max(1, len(h) - 1)
    # deterministic signs: the largest-magnitude entry of each PMD is positive
    signs = np.sign(vt[np.arange(len(vt)), np.argmax(np.abs(vt), axis=1)])
    signs[signs == 0] = 1.0
    return mean, vt * signs[:, None], var


def box_multiples(scores: np.ndarray, coverage: float = 0.9,
                  groups: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Score mean, std and, per m, the k whose box mean ± k·std over PMDs 1..m holds coverage.

    With ``groups`` (one label per score row), k is the smallest for which the box holds
    ``coverage`` of *every* group's rows (seed 000 §II.B: the groups are equally important).
    """
    mu, sd = scores.mean(axis=0), scores.std(axis=0)
    safe = np.where(sd > 1e-12, sd, np.inf)
    r = np.abs(scores - mu) / safe
    labels = [None] if groups is None else list(np.unique(groups))
    ks = np.zeros(scores.shape[1])
    for m in range(1, scores.shape[1] + 1):
        worst = r[:, :m].max(axis=1)
        ks[m - 1] = max(float(np.quantile(worst if g is None else worst[groups == g], coverage,
                                          method="higher")) for g in labels)
    return mu, sd, ks


#: What the fit does with mapped samples outside the joint limits.
LIMIT_RULES = ("clip", "drop")
#: Which data the workspace box must hold ``coverage`` of: all samples pooled (seed 000 §IV)
#: or each Table I group's samples.
BOX_RULES = ("all", "groups")


def fit_basis(mapping: JointMapping, samples: GloveSamples, origin: str = "mode",
              coverage: float = 0.9, protocol: dict | None = None,
              limits: str = "clip", box: str = "all") -> PmdBasis:
    """Fit the PMD basis of ``mapping.hand`` from calibrated glove samples.

    ``limits="clip"`` puts out-of-limit joints on their limits (the hand is driven so; a thumb
    in full opposition, often past the SAH's abduction limit, stays in the data), ``"drop"``
    keeps only configurations entirely within the limits. ``box="all"`` sizes the workspace
    box to hold ``coverage`` of all samples (the seed's), ``"groups"`` of each group's.
    """
    if origin not in ("mode", "mean"):
        raise SpecError("--origin", None, f"expected mode or mean, got {origin!r}")
    if limits not in LIMIT_RULES:
        raise SpecError("--limits", None, f"expected clip or drop, got {limits!r}")
    if box not in BOX_RULES:
        raise SpecError("--box", None, f"expected all or groups, got {box!r}")
    if tuple(samples.channels) != tuple(mapping.source_names):
        raise SpecError(mapping.hand.source, "mapping", "samples are not over the mapping's "
                        "source channels")
    lower, upper = independent_limits(mapping)
    h_all = map_unclipped(mapping, samples.human)
    keep, out = in_limits(h_all, lower, upper)
    counts, edges = histograms(h_all, lower, upper)  # Fig. 3: out-of-limit values too
    if limits == "clip":
        h_all = np.clip(h_all, lower, upper)
        keep = np.ones(len(h_all), dtype=bool)
    names = mapping.target_names
    h = h_all[keep]
    if len(h) < len(names) + 1:
        raise SpecError(mapping.hand.source, "limits", f"only {len(h)} of {len(h_all)} mapped "
                        f"samples are within the joint limits; need at least {len(names) + 1}")
    mean, comps, var = pca(h)
    h0 = mode_origin(h) if origin == "mode" else mean
    mu, sd, ks = box_multiples((h - h0) @ comps.T, coverage,
                               samples.groups[keep] if box == "groups" else None)
    extra = {"box_rule": box} if box != "all" else {}
    return PmdBasis(
        mapping.hand.name, tuple(names), h0, mean, comps, var, mu, sd, ks, lower, upper,
        origin, coverage, int(len(h)), int(len(h_all)),
        {n: int(c) for n, c in zip(names, out.sum(axis=0), strict=True)},
        dict(protocol if protocol is not None else samples.protocol), list(samples.sources),
        samples.source_hash, counts, edges, h.astype(np.float32), samples.groups[keep],
        extra)
