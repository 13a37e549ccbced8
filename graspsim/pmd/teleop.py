"""Teleoperation through the PMD space (seed 000 §IV.B): glove → direct mapping → robot joints
→ the hand's m-PMD space, clipped to its 90 % box → robot joints.

``PmdMapping`` has the interface of :class:`~graspsim.mapping.joints.JointMapping`
(``independent``, ``full``, ``targets``, ``hand``, ``fingers``), so sessions, fingertip
agreement and trials use it unchanged; it remembers the last frame's PMD coordinates for
logging.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError, SpecError
from graspsim.hands.spec import HandSpec
from graspsim.mapping.joints import JointMapping
from graspsim.pmd.basis import PmdBasis, load_basis
from graspsim.types import JointTargets

MAPPING_KINDS = ("direct", "pmd:M")


class PmdMapping:
    """A direct mapping followed by projection into an m-PMD space (clipped to its box)."""

    def __init__(self, direct: JointMapping, basis: PmdBasis, m: int, box: bool = True):
        if basis.hand != direct.hand.name or tuple(basis.joint_names) != tuple(
                direct.target_names):
            raise SpecError(basis.sources[0] if basis.sources else basis.hand, "joint_names",
                            f"the PMD basis of {basis.hand!r} does not fit the independent "
                            f"joints of {direct.hand.name!r}")
        if not 1 <= m <= basis.dim:
            raise GraspSimError(f"--mapping pmd:{m}: m must be 1..{basis.dim} for "
                                f"{direct.hand.name}")
        self.direct, self.basis, self.m, self.box = direct, basis, m, box
        self.hand: HandSpec = direct.hand
        self.source_names = direct.source_names
        self.fingers = direct.fingers
        self.coordinate_names = tuple(f"pmd{k + 1}" for k in range(m))
        self._proj = basis.projector(m, clip_to_box=box)
        self._lo, self._hi = direct._independent_limits()
        self.last_coordinates: np.ndarray | None = None

    @property
    def target_names(self) -> tuple[str, ...]:
        """The robot's independent joints."""
        return self.direct.target_names

    def coordinates(self, human: np.ndarray) -> np.ndarray:
        """m-PMD coordinates (..., m) of the directly mapped human angles (box-clipped)."""
        h = self.direct.independent(human)
        if h.ndim == 1:
            return self._proj.coordinates(h)
        q = (h - self.basis.origin) @ self._proj.rows.T
        return np.clip(q, self._proj.lo, self._proj.hi) if self.box else q

    def independent(self, human: np.ndarray) -> np.ndarray:
        """Independent robot joints: the mapped posture's image in the m-PMD space."""
        q = self.coordinates(human)
        if np.ndim(q) == 1:
            self.last_coordinates = q
        h = self.basis.origin + q @ self._proj.rows
        return np.clip(h, self._lo, self._hi)

    def full(self, human: np.ndarray) -> np.ndarray:
        """Every robot joint (couplings applied, clipped) over ``hand.joint_names``."""
        return self.hand.expand(self.independent(human))

    def targets(self, human: np.ndarray) -> JointTargets:
        """Named joint targets for one frame of human angles."""
        return JointTargets(self.hand.name, self.hand.joint_names, self.full(human))


def parse_mapping_kind(text: str) -> tuple[str, int | None]:
    """``direct`` → ("direct", None); ``pmd:3`` → ("pmd", 3)."""
    if text == "direct":
        return "direct", None
    match = re.fullmatch(r"pmd:(\d+)", text or "")
    if not match or int(match.group(1)) < 1:
        raise GraspSimError(f"--mapping: expected direct or pmd:M (M >= 1), got {text!r}")
    return "pmd", int(match.group(1))


def basis_folder(hand: HandSpec) -> Path:
    """Where a hand's PMD basis lives: ``pmd/`` beside its hand.yaml."""
    return Path(hand.source).parent / "pmd"


def mapping_for(hand: HandSpec, kind: str = "direct"):
    """The hand's glove mapping of this kind (``direct`` or ``pmd:M``).

    A human hand model always takes the glove directly (the glove is its own posture).
    """
    from graspsim.mapping.joints import compile_mapping

    direct = compile_mapping(hand)
    name, m = parse_mapping_kind(kind)
    if name == "direct" or hand.human_params is not None:
        return direct
    folder = basis_folder(hand)
    if not (folder / "manifest.json").is_file():
        raise SpecError(folder / "manifest.json", None, f"{hand.name} has no PMD basis for "
                        f"--mapping {kind}; fit one: graspsim pmd fit SESSION --hand "
                        f"{hand.name} -o {folder}")
    return PmdMapping(direct, load_basis(folder), m)
