"""Seed 001's 10-DoF forward-kinematic hand: thumb, index and middle with personal bones and
thumb offsets (alpha_abd, gamma_roll); no simulator.

Frames (Fig. 2b): base on the back of the hand, x distal, y dorsal, z ulnar (the radial side,
where the thumb is, is -z). Every bone's local x runs along the bone and flexion turns about
its local z. Flexion is positive toward the palm, abduction positive toward the thumb. The
thumb metacarpal frame at the zero pose is R_Y(alpha_abd); the proximal phalanx adds R_X(gamma_roll)
(Eqs. 2 and 4). Index/middle DIP follow the PIP by ``dip_ratio``. Lengths in mm.
"""

from __future__ import annotations

import math

import numpy as np

from graspsim.types import STRETCH_JOINTS

#: Bone order of the ten-bone vector (matches graspsim.glove.stretch_synthetic.BONES).
BONES: tuple[str, ...] = ("index.dp", "index.mp", "index.pp", "middle.dp", "middle.mp",
                          "middle.pp", "thumb.dp", "thumb.pp", "thumb.mb", "index.mb")
#: Their sum as fractions of hand length (Buchholz ratios), to turn bones into a hand length.
BONE_RATIOS_SUM = 0.097 + 0.143 + 0.265 + 0.108 + 0.170 + 0.277 + 0.158 + 0.196 + 0.251 + 0.374
MIDDLE_MB_RATIO = 0.373 / 0.374
KNUCKLE_SPACING = 0.26  # index-middle MCP spacing as a fraction of the index metacarpal
THUMB_CMC = (0.12, -0.10, -0.28)  # thumb CMC position (x, y, z beyond the index) / index MB
DEFAULT_DIP_RATIO = 2.0 / 3.0
TIPS: tuple[str, ...] = ("thumb", "index", "middle")


def rot_x(a):
    """Rotation matrices about x for an array of angles (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                     np.stack([z, s, c], -1)], -2)


def rot_y(a):
    """Rotation matrices about y for an array of angles (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1),
                     np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    """Rotation matrices about z for an array of angles (..., 3, 3)."""
    a = np.asarray(a, dtype=float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


_J = {j: i for i, j in enumerate(STRETCH_JOINTS)}
_B = {b: i for i, b in enumerate(BONES)}


def thumb_rotations(alpha: float, gamma: float, angles: np.ndarray):
    """Thumb metacarpal, proximal and distal frames (n, 3, 3) for angles (n, 10, rad)."""
    q = np.atleast_2d(angles)
    r_meta = rot_y(alpha + q[:, _J["thumb.cmc_abd"]]) @ rot_z(-q[:, _J["thumb.cmc_flex"]])
    r_prox = r_meta @ rot_x(np.full(len(q), gamma)) @ rot_z(-q[:, _J["thumb.mcp"]])
    r_dist = r_prox @ rot_z(-q[:, _J["thumb.ip"]])
    return r_meta, r_prox, r_dist


def _finger_tips(base, pp, mp, dp, mcp, abd, pip, dip):
    a1, a2 = mcp, mcp + pip
    a3 = a2 + dip
    vx = pp * np.cos(a1) + mp * np.cos(a2) + dp * np.cos(a3)
    vy = -(pp * np.sin(a1) + mp * np.sin(a2) + dp * np.sin(a3))
    return np.stack([base[0] + vx * np.cos(abd), base[1] + vy,
                     base[2] - vx * np.sin(abd)], -1)


def fingertip_positions(bones_mm, alpha: float, gamma: float, angles: np.ndarray,
                        dip_ratio: float = DEFAULT_DIP_RATIO) -> np.ndarray:
    """Thumb, index and middle tip positions (n, 3, 3) in mm for angles (n, 10, rad)."""
    b = np.asarray(bones_mm, dtype=float)
    q = np.atleast_2d(np.asarray(angles, dtype=float))
    imb = b[_B["index.mb"]]
    s = KNUCKLE_SPACING * imb
    index = _finger_tips((imb, 0.0, -s / 2), b[_B["index.pp"]], b[_B["index.mp"]],
                         b[_B["index.dp"]], q[:, _J["index.mcp_flex"]],
                         q[:, _J["index.mcp_abd"]], q[:, _J["index.pip"]],
                         dip_ratio * q[:, _J["index.pip"]])
    middle = _finger_tips((imb * MIDDLE_MB_RATIO, 0.0, s / 2), b[_B["middle.pp"]],
                          b[_B["middle.mp"]], b[_B["middle.dp"]], q[:, _J["middle.mcp_flex"]],
                          q[:, _J["middle.mcp_abd"]], q[:, _J["middle.pip"]],
                          dip_ratio * q[:, _J["middle.pip"]])
    r_meta, r_prox, r_dist = thumb_rotations(alpha, gamma, q)
    cmc = np.array([THUMB_CMC[0] * imb, THUMB_CMC[1] * imb, -s / 2 + THUMB_CMC[2] * imb])
    thumb = (cmc + r_meta[:, :, 0] * b[_B["thumb.mb"]] + r_prox[:, :, 0] * b[_B["thumb.pp"]]
             + r_dist[:, :, 0] * b[_B["thumb.dp"]])
    return np.stack([thumb, index, middle], axis=1)


class FingertipModel:
    """Per-frame fingertip FK for one personal hand, in plain floats (fast for one frame)."""

    def __init__(self, bones_mm, alpha: float, gamma: float,
                 dip_ratio: float = DEFAULT_DIP_RATIO):
        b = [float(v) for v in bones_mm]
        self.b, self.alpha, self.gamma, self.dip = b, float(alpha), float(gamma), float(dip_ratio)
        imb = b[_B["index.mb"]]
        s = KNUCKLE_SPACING * imb
        self._bases = ((imb, 0.0, -s / 2), (imb * MIDDLE_MB_RATIO, 0.0, s / 2))
        self._cmc = (THUMB_CMC[0] * imb, THUMB_CMC[1] * imb, -s / 2 + THUMB_CMC[2] * imb)
        self._cg, self._sg = math.cos(gamma), math.sin(gamma)

    def tips(self, q) -> list[tuple[float, float, float]]:
        """Thumb, index and middle tip (mm) for one frame of ten joint angles (rad)."""
        b, cos, sin = self.b, math.cos, math.sin
        out = [(0.0, 0.0, 0.0)]
        for k, (base, (pp, mp, dp), (i_mcp, i_abd, i_pip)) in enumerate((
                (self._bases[0], (b[2], b[1], b[0]), (4, 5, 6)),
                (self._bases[1], (b[5], b[4], b[3]), (7, 8, 9)))):
            a1 = q[i_mcp]
            a2 = a1 + q[i_pip]
            a3 = a2 + self.dip * q[i_pip]
            vx = pp * cos(a1) + mp * cos(a2) + dp * cos(a3)
            vy = -(pp * sin(a1) + mp * sin(a2) + dp * sin(a3))
            ab = q[i_abd]
            out.append((base[0] + vx * cos(ab), base[1] + vy, base[2] - vx * sin(ab)))
            del k
        # thumb: R_meta = Ry(alpha+abd) Rz(-flex); R_prox = R_meta Rx(gamma) Rz(-mcp); ...
        ya = self.alpha + q[1]
        cy, sy = cos(ya), sin(ya)
        cf, sf = cos(-q[0]), sin(-q[0])
        m = ((cy * cf, -cy * sf, sy), (sf, cf, 0.0), (-sy * cf, sy * sf, cy))
        cg, sg = self._cg, self._sg
        rx = tuple((r[0], r[1] * cg + r[2] * sg, -r[1] * sg + r[2] * cg) for r in m)
        cm, sm = cos(-q[2]), sin(-q[2])
        p = tuple((r[0] * cm + r[1] * sm, -r[0] * sm + r[1] * cm, r[2]) for r in rx)
        a = -q[3]
        ci, si = cos(a), sin(a)
        d0 = tuple(r[0] * ci + r[1] * si for r in p)
        mb, tpp, tdp = b[8], b[7], b[6]
        c = self._cmc
        out[0] = tuple(c[i] + m[i][0] * mb + p[i][0] * tpp + d0[i] * tdp for i in range(3))
        return out
