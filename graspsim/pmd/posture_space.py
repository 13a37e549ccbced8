"""Posture spaces a grasp planner searches (seed 000 §IV.A): full joints, m PMDs, m eigengrasps.

A space is affine over a hand's independent joints: ``h = clip(origin + q @ directions)``
with coordinates ``q`` held in a box and ``h`` clipped to the joint limits; coordinates of a
posture are its least-squares (orthogonal) projection, ``q = (h − origin) @ directionsᵀ``.

- ``joints``: every independent joint on its own (origin 0, identity directions, the box is
  the joint limits, one step = a quarter of the joint's range).
- ``pmd:M``: the hand's fitted PMD basis (``models/<hand>/pmd/``): origin h̄, the first M
  PMDs, the 90 % box, one step = the fitted data's spread along the PMD.
- ``eigen:M``: eigengrasps derived from data: the PCA of the hand's postures while holding
  a grasp (``hold`` frames of the shipped grasp recordings, ``recordings/synthetic``,
  mapped through the hand's direct mapping); origin their mean, the 90 % box of their
  first M coordinates, one step = their spread.

Pure numpy; the planner of ``sim/search.py`` moves candidates through ``posture`` and
``coordinates``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError, SpecError
from graspsim.hands.spec import HandSpec

#: what ``--posture-space`` accepts (M: a number of directions)
SPACE_KINDS = ("joints", "pmd:M", "eigen:M")


@dataclass(frozen=True)
class PostureSpace:
    """An affine posture space over a hand's independent joints (radians)."""

    label: str  # joints, pmd:3, eigen:3
    joint_names: tuple[str, ...]
    origin: np.ndarray  # (J,)
    directions: np.ndarray  # (m, J), orthonormal rows
    low: np.ndarray  # (m,) coordinate box
    high: np.ndarray
    scale: np.ndarray  # (m,) one search step along each direction (rad)
    joint_lower: np.ndarray  # (J,)
    joint_upper: np.ndarray
    source: str = ""

    @property
    def dim(self) -> int:
        """Number of coordinates m."""
        return len(self.directions)

    @property
    def kind(self) -> str:
        """``joints``, ``pmd`` or ``eigen``."""
        return self.label.split(":")[0]

    def coordinates(self, h: np.ndarray) -> np.ndarray:
        """Coordinates (..., m) of postures (..., J): their orthogonal projection, unclipped."""
        return (np.asarray(h, dtype=float) - self.origin) @ self.directions.T

    def clip(self, q: np.ndarray) -> np.ndarray:
        """Coordinates held in the space's box."""
        return np.clip(np.asarray(q, dtype=float), self.low, self.high)

    def posture(self, q: np.ndarray) -> np.ndarray:
        """The posture (..., J) of coordinates (..., m): box-clipped, then joint-limit-clipped."""
        h = self.origin + self.clip(q) @ self.directions
        return np.clip(h, self.joint_lower, self.joint_upper)

    def project(self, h: np.ndarray) -> np.ndarray:
        """The posture's image in the space (back in joint space)."""
        return self.posture(self.coordinates(h))


def parse_posture_space(text: str) -> tuple[str, int | None]:
    """``joints`` → ("joints", None); ``pmd:3`` → ("pmd", 3); ``eigen:2`` → ("eigen", 2)."""
    if text == "joints":
        return "joints", None
    match = re.fullmatch(r"(pmd|eigen):(\d+)", text or "")
    if not match or int(match.group(2)) < 1:
        raise GraspSimError("--posture-space: expected rule, " + ", ".join(SPACE_KINDS) + " "
                            f"(M >= 1), got {text!r}")
    return match.group(1), int(match.group(2))


def _limits(hand: HandSpec) -> tuple[np.ndarray, np.ndarray]:
    idx = [hand.joint_names.index(n) for n in hand.independent_joints]
    return np.asarray(hand.lower, float)[idx], np.asarray(hand.upper, float)[idx]


def _check_m(label: str, m: int, dim: int, hand: HandSpec) -> None:
    if not 1 <= m <= dim:
        raise GraspSimError(f"--posture-space {label}: M must be 1..{dim} for {hand.name}")


def joint_space(hand: HandSpec) -> PostureSpace:
    """Every independent joint on its own, boxed by the joint limits."""
    lo, hi = _limits(hand)
    j = len(lo)
    return PostureSpace("joints", tuple(hand.independent_joints), np.zeros(j), np.eye(j),
                        lo.copy(), hi.copy(), (hi - lo) / 4.0, lo, hi, "joint limits")


def pmd_space(hand: HandSpec, m: int, basis=None) -> PostureSpace:
    """The first m PMDs of the hand's fitted basis (``pmd/`` beside its hand.yaml), 90 % box."""
    from graspsim.pmd.basis import load_basis

    folder = Path(hand.source).parent / "pmd"
    if basis is None:
        if not (folder / "manifest.json").is_file():
            raise SpecError(folder / "manifest.json", None,
                            f"{hand.name} has no PMD basis for --posture-space pmd:{m}; fit "
                            f"one: graspsim pmd fit SESSION --hand {hand.name} -o {folder}")
        basis = load_basis(folder)
    if tuple(basis.joint_names) != tuple(hand.independent_joints):
        raise SpecError(folder / "manifest.json", "joint_names", f"the PMD basis of "
                        f"{basis.hand!r} does not fit the independent joints of {hand.name!r}")
    _check_m(f"pmd:{m}", m, basis.dim, hand)
    lo, hi = basis.box(m)
    jlo, jhi = _limits(hand)
    return PostureSpace(f"pmd:{m}", tuple(hand.independent_joints), basis.origin.copy(),
                        basis.components[:m].copy(), lo, hi, basis.score_std[:m].copy(),
                        jlo, jhi, f"PMD basis of {basis.hand}, {basis.sample_count} samples, "
                        f"sha256 {basis.source_hash[:16]}")


def default_grasp_recordings() -> list[Path]:
    """The shipped grasp recordings (recordings/synthetic/*/<type>_NN.csv)."""
    from graspsim.assets import data_dir

    return sorted((data_dir("recordings") / "synthetic").glob("*/*_[0-9][0-9].csv"))


def grasp_postures(hand: HandSpec, files: list[Path]) -> np.ndarray:
    """The hand's postures (independent joints, directly mapped, clipped) in hold frames."""
    from graspsim.mapping.joints import compile_mapping
    from graspsim.pmd.analysis import heldout_postures

    if not files:
        raise GraspSimError("--posture-space eigen:M: no grasp recordings to derive "
                            "eigengrasps from")
    postures, hold = heldout_postures(list(files), compile_mapping(hand))
    return postures[hold]


def eigen_space(hand: HandSpec, m: int, files: list[Path] | None = None,
                coverage: float = 0.9) -> PostureSpace:
    """The first m eigengrasps: PCA of the hand's hold postures over the grasp recordings."""
    from graspsim.pmd.fit import box_multiples, pca

    files = default_grasp_recordings() if files is None else [Path(f) for f in files]
    h = grasp_postures(hand, files)
    j = len(hand.independent_joints)
    _check_m(f"eigen:{m}", m, j, hand)
    if len(h) < j + 1:
        raise GraspSimError(f"--posture-space eigen:{m}: {len(h)} hold frames in "
                            f"{len(files)} recordings; need at least {j + 1}")
    mean, comps, _ = pca(h)
    mu, sd, ks = box_multiples((h - mean) @ comps.T, coverage)
    half = ks[m - 1] * sd[:m]
    jlo, jhi = _limits(hand)
    return PostureSpace(f"eigen:{m}", tuple(hand.independent_joints), mean, comps[:m].copy(),
                        mu[:m] - half, mu[:m] + half, sd[:m].copy(), jlo, jhi,
                        f"PCA of {len(h)} hold frames of {len(files)} grasp recordings")


#: (hand.yaml, m) -> eigengrasp space, built once per process (mapping 400 files takes s)
_EIGEN: dict[tuple[str, int], PostureSpace] = {}


def _default_eigen(hand: HandSpec, m: int) -> PostureSpace:
    key = (str(Path(hand.source).resolve()), m)
    if key not in _EIGEN:
        _EIGEN[key] = eigen_space(hand, m)
    return _EIGEN[key]


def posture_space(hand: HandSpec, text: str) -> PostureSpace:
    """The hand's posture space named by ``text`` (joints, pmd:M, eigen:M)."""
    kind, m = parse_posture_space(text)
    if kind == "joints":
        return joint_space(hand)
    if kind == "pmd":
        return pmd_space(hand, m)
    return _default_eigen(hand, m)
