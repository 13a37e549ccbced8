"""Synthetic stretch-glove subjects with ground truth (seed 001); see docs/stretch-glove.md.

A subject has ten bone lengths, thumb offsets (alpha_abd, gamma_roll), a distal-joint coupling
and joint moment arms that scale with hand size. The glove is one sensing layer for everyone:
nine traces of fixed rest length, anchored at bone midpoints, so wearing it pre-stretches each
trace by an amount set by the bones it spans. Joint motion adds length through moment arms
(with off-diagonal mechanical coupling); the liquid-metal response is hyperlinear
(dR/R0 = G e + G2 e^2); ADC counts carry per-channel offset, gain, drift and white noise.
Sessions: don/doff (worn at zero pose / removed), the eight refinement poses, free motion.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspsim.glove import stretch_protocol as sp
from graspsim.safety import atomic_output
from graspsim.types import STRETCH9_CHANNELS, STRETCH_JOINTS, Recording

#: The ten bones (seed 001, Fig. 2b / Table 1, plus the index metacarpal; docs/stretch-glove.md).
BONES: tuple[str, ...] = ("index.dp", "index.mp", "index.pp", "middle.dp", "middle.mp",
                          "middle.pp", "thumb.dp", "thumb.pp", "thumb.mb", "index.mb")
#: Bone length as a fraction of hand length (Buchholz et al. 1992, facts.md section 4).
BONE_RATIOS = np.array([0.097, 0.143, 0.265, 0.108, 0.170, 0.277, 0.158, 0.196, 0.251, 0.374])
MIDDLE_MB_RATIO = 0.373 / 0.374  # middle metacarpal from the index one (not sensed)
BONE_IID = 0.045  # individual bone variation beyond hand size (relative std)
_B = {b: i for i, b in enumerate(BONES)}
_J = {j: i for i, j in enumerate(STRETCH_JOINTS)}
N_JOINTS = len(STRETCH_JOINTS)

#: Joint ranges (deg) of the synthetic motion, STRETCH_JOINTS order (facts.md section 4).
RANGE_DEG = np.array([[-10, 45], [0, 55], [0, 60], [-5, 80], [-10, 90], [-15, 20], [0, 100],
                      [-10, 90], [-12, 12], [0, 100]], dtype=float)

#: Anchor-to-anchor span of each trace at the zero pose, as weights on the bone lengths.
_SPAN = np.zeros((9, 10))
for _i, _terms in enumerate([
    {"thumb.pp": 0.5, "thumb.dp": 0.5},  # t_ip
    {"thumb.mb": 0.5, "thumb.pp": 0.5},  # t_mcp
    {"thumb.mb": 0.5, "index.mb": 0.25},  # t_cmc_flex: back-of-hand anchor to MB midpoint
    {"thumb.mb": 0.45, "index.mb": 0.35, "index.pp": 0.15},  # t_cmc_abd: the thumb web
    {"index.pp": 0.5, "index.mp": 0.5},  # i_pip
    {"index.mb": 0.5, "index.pp": 0.5},  # i_mcp
    {"middle.pp": 0.5, "middle.mp": 0.5},  # m_pip
    {"index.mb": 0.5 * MIDDLE_MB_RATIO, "middle.pp": 0.5},  # m_mcp
    {"index.pp": 0.2, "middle.pp": 0.2, "index.mb": 0.15},  # im_abd: across the PP midpoints
]):
    for _b, _w in _terms.items():
        _SPAN[_i, _B[_b]] = _w
#: Unstretched trace lengths (m): 95 % of the spans of a 160 mm hand, so every wearer
#: pre-stretches the layer (the seed sized it below a 1st-percentile female finger).
REST_LENGTH = 0.95 * _SPAN @ (0.160 * BONE_RATIOS)
#: Moment arms (m, for a 190 mm hand): trace elongation per radian of each joint (9 x 10).
#: Diagonal terms are the joint under the trace; off-diagonal terms are mechanical coupling.
_ARM = np.zeros((9, 10))
for (_s, _j), _a in {
    (0, "thumb.ip"): 6.5e-3, (0, "thumb.mcp"): 0.6e-3,
    (1, "thumb.mcp"): 7.5e-3, (1, "thumb.ip"): 0.5e-3, (1, "thumb.cmc_flex"): 0.8e-3,
    (2, "thumb.cmc_flex"): 6.0e-3, (2, "thumb.cmc_abd"): 1.2e-3,
    (3, "thumb.cmc_abd"): 9.0e-3, (3, "thumb.cmc_flex"): 1.8e-3, (3, "index.mcp_abd"): 2.5e-3,
    (3, "index.mcp_flex"): 0.8e-3,
    (4, "index.pip"): 6.5e-3, (4, "index.mcp_flex"): 0.5e-3,
    (5, "index.mcp_flex"): 9.0e-3, (5, "middle.mcp_flex"): 1.2e-3, (5, "index.pip"): 0.4e-3,
    (6, "middle.pip"): 7.0e-3, (6, "middle.mcp_flex"): 0.5e-3,
    (7, "middle.mcp_flex"): 9.5e-3, (7, "index.mcp_flex"): 1.2e-3, (7, "middle.pip"): 0.4e-3,
    (8, "index.mcp_abd"): 7.0e-3, (8, "middle.mcp_abd"): -7.0e-3, (8, "index.mcp_flex"): 0.6e-3,
    (8, "middle.mcp_flex"): 0.6e-3,
}.items():
    _ARM[_s, _J[_j]] = _a
GAUGE = 3.4  # linear gauge factor of the multi-stiffness trace (seed 001)
GAUGE2 = 2.5  # quadratic term: the hyperlinear response at large strain (assumption)
COUNTS_PER_UNIT = 9000.0  # ADC counts per unit dR/R0 (8 mA into ~2 ohm, ADS1115 gain)
COUNTS_OFFSET = 4000.0
NOISE_COUNTS = 12.0
ANCHOR_STD = 0.4e-3  # anchor placement scatter per donning (m)
REFERENCE_HAND = 0.19


@dataclass(frozen=True)
class StretchSubject:
    """One synthetic wearer: true bones (m), thumb offsets (rad), moment-arm scale, glove unit."""

    name: str
    hand_length: float
    bones: np.ndarray
    alpha_abd: float
    gamma_roll: float
    dip_ratio: float
    arm_scale: np.ndarray  # per trace, multiplies the moment arms
    gain: np.ndarray  # per channel, the glove's ADC gain spread
    offset: np.ndarray  # per channel ADC offset (counts)
    meta: dict = field(default_factory=dict)

    @property
    def group(self) -> str:
        """Hand-size group, as the seed's small / large hands."""
        return "small" if self.hand_length < 0.18 else "large"

    def bone(self, name: str) -> float:
        """One true bone length (m)."""
        return float(self.bones[_B[name]])


def make_stretch_subject(name: str, rng: np.random.Generator,
                         male: bool | None = None) -> StretchSubject:
    """A random subject: hand length by sex, bones by Buchholz ratios with individual spread."""
    male = bool(rng.random() < 9 / 13) if male is None else male
    L = float(np.clip(rng.normal(0.190, 0.009) if male else rng.normal(0.172, 0.008), 0.15, 0.22))
    bones = L * BONE_RATIOS * (1.0 + BONE_IID * rng.standard_normal(len(BONES)))
    s = L / REFERENCE_HAND
    return StretchSubject(
        name=name, hand_length=L, bones=bones,
        alpha_abd=float(np.deg2rad(rng.normal(40.0, 6.0))),
        gamma_roll=float(np.deg2rad(rng.normal(-70.0, 8.0))),
        dip_ratio=float(rng.uniform(0.55, 0.8)),
        arm_scale=s * (1.0 + 0.06 * rng.standard_normal(9)),
        gain=1.0 + 0.01 * rng.standard_normal(9),
        offset=COUNTS_OFFSET + 40.0 * rng.standard_normal(9),
        meta={"sex": "male" if male else "female"})


def make_stretch_subjects(n: int, rng: np.random.Generator) -> list[StretchSubject]:
    """``n`` subjects, named p01, p02, ...; nine males to four females on average."""
    return [make_stretch_subject(f"p{i + 1:02d}", rng) for i in range(n)]


def prestretch_span(subject: StretchSubject, anchor_jitter: np.ndarray | None = None) -> np.ndarray:
    """Anchor-to-anchor length (m) of each trace at the zero pose."""
    span = _SPAN @ subject.bones
    return span if anchor_jitter is None else span + anchor_jitter


def sensor_counts(subject: StretchSubject, angles: np.ndarray, rng: np.random.Generator,
                  anchor_jitter: np.ndarray | None = None, worn: bool = True) -> np.ndarray:
    """ADC counts (frames, 9) for joint angles (frames, 10, rad); ``worn=False``: at rest."""
    angles = np.atleast_2d(np.asarray(angles, dtype=float))
    k = angles.shape[0]
    if worn:
        span = prestretch_span(subject, anchor_jitter)
        length = span[None, :] + angles @ (_ARM * subject.arm_scale[:, None]).T
        strain = np.maximum(length / REST_LENGTH[None, :] - 1.0, 0.0)
    else:
        strain = np.zeros((k, 9))
    ratio = GAUGE * strain + GAUGE2 * strain ** 2
    drift = np.cumsum(rng.normal(0.0, 0.05, (k, 9)), axis=0)  # slow baseline wander (counts)
    counts = (subject.offset + COUNTS_PER_UNIT * subject.gain * ratio + drift
              + rng.normal(0.0, NOISE_COUNTS, (k, 9)))
    return np.clip(np.rint(counts), 0, 65535)


def _smooth_noise(rng: np.random.Generator, n: int, rate_hz: float, tau_s: float,
                  dims: int) -> np.ndarray:
    """Unit-variance Gaussian noise low-passed with time constant ``tau_s`` (per column)."""
    from scipy.signal import lfilter

    a = np.exp(-1.0 / (tau_s * rate_hz))
    x = rng.standard_normal((n + 200, dims))
    for _ in range(2):  # second-order: smooth velocities
        x = lfilter([1.0 - a], [1.0, -a], x, axis=0)
    x = x[200:]
    return x / np.maximum(x.std(axis=0), 1e-12)


def free_motion(rng: np.random.Generator, seconds: float = 65.0,
                rate_hz: float = sp.RATE_HZ) -> np.ndarray:
    """Free hand motion (frames, 10, rad): synergies (grasp, opposition, spread) plus own moves."""
    n = int(round(seconds * rate_hz))
    latent = _smooth_noise(rng, n, rate_hz, 0.45, 3)
    own = _smooth_noise(rng, n, rate_hz, 0.3, N_JOINTS)
    grasp = np.array([0.5, 0.3, 0.6, 0.6, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0])
    oppose = np.array([1.0, 1.0, 0.5, 0.4, 0.0, -0.3, 0.0, 0.0, 0.0, 0.0])
    spread = np.array([0.0, 0.4, 0.0, 0.0, -0.3, 1.0, 0.0, -0.3, -0.6, 0.0])
    z = latent @ np.vstack([grasp, oppose, spread]) + 0.7 * own
    lo, hi = np.deg2rad(RANGE_DEG[:, 0]), np.deg2rad(RANGE_DEG[:, 1])
    return lo + (hi - lo) / (1.0 + np.exp(-1.2 * z))


#: The eight refinement poses (seed 001, Fig. 3a): target angles (deg) of the moving joints.
REFINEMENT_POSES: dict[str, dict[str, float]] = {
    "thumb_ip_flex": {"thumb.ip": 70},
    "thumb_mcp_flex": {"thumb.mcp": 55},
    "thumb_cmc_flex": {"thumb.cmc_flex": 40},
    "thumb_cmc_abd": {"thumb.cmc_abd": 50},
    "finger_pip_flex": {"index.pip": 90, "middle.pip": 90},
    "finger_mcp_flex": {"index.mcp_flex": 80, "middle.mcp_flex": 80},
    "finger_abd": {"index.mcp_abd": 15, "middle.mcp_abd": -8},
    "fist": {"index.mcp_flex": 75, "index.pip": 85, "middle.mcp_flex": 75, "middle.pip": 85,
             "thumb.mcp": 40, "thumb.ip": 50},
}


def refinement_motion(rng: np.random.Generator, cycles: int = 6, rate_hz: float = sp.RATE_HZ,
                      cycle_s: float = 2.0) -> tuple[np.ndarray, tuple[str, ...]]:
    """Each refinement pose ``cycles`` times (zero -> pose -> zero); angles (rad) and labels."""
    n = int(round(cycle_s * rate_hz))
    phase = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    blocks, labels = [], []
    for pose, targets in REFINEMENT_POSES.items():
        target = np.zeros(N_JOINTS)
        for j, deg in targets.items():
            target[_J[j]] = np.deg2rad(deg)
        for _ in range(cycles):
            amp = rng.uniform(0.7, 1.0)
            tremor = np.deg2rad(0.6) * _smooth_noise(rng, n, rate_hz, 0.15, N_JOINTS)
            blocks.append(phase[:, None] * amp * target[None, :] + tremor)
            labels += [pose] * n
    return np.vstack(blocks), tuple(labels)


def with_dip(subject: StretchSubject, angles: np.ndarray) -> np.ndarray:
    """Index and middle DIP angles (frames, 2) that follow the PIP (the subject's own ratio)."""
    return subject.dip_ratio * angles[:, [_J["index.pip"], _J["middle.pip"]]]


def session_with_truth(subject: StretchSubject, rng: np.random.Generator, donnings: int = 5,
                       cycles: int = 6, free_s: float = 65.0,
                       rate_hz: float = sp.RATE_HZ) -> tuple[Recording, np.ndarray]:
    """A session recording (raw counts, labels) and its true joint angles (frames, 10, rad)."""
    parts, angles, labels = [], [], []
    worn_n, rest_n = int(2 * rate_hz), int(rate_hz)
    jitter = None
    for _ in range(donnings):
        jitter = rng.normal(0.0, ANCHOR_STD, 9)
        still = np.deg2rad(0.4) * rng.standard_normal((worn_n, N_JOINTS))
        parts.append(sensor_counts(subject, still, rng, jitter))
        angles.append(still)
        labels += ["worn"] * worn_n
        parts.append(sensor_counts(subject, np.zeros((rest_n, N_JOINTS)), rng, worn=False))
        angles.append(np.zeros((rest_n, N_JOINTS)))
        labels += ["rest"] * rest_n
    # the glove goes on once more and stays on for the motion
    jitter = rng.normal(0.0, ANCHOR_STD, 9)
    still = np.deg2rad(0.4) * rng.standard_normal((worn_n, N_JOINTS))
    parts.append(sensor_counts(subject, still, rng, jitter))
    angles.append(still)
    labels += ["worn"] * worn_n
    if cycles:
        ref, ref_labels = refinement_motion(rng, cycles, rate_hz)
        parts.append(sensor_counts(subject, ref, rng, jitter))
        angles.append(ref)
        labels += list(ref_labels)
    if free_s:
        free = free_motion(rng, free_s, rate_hz)
        parts.append(sensor_counts(subject, free, rng, jitter))
        angles.append(free)
        labels += ["free"] * len(free)
    values = np.vstack(parts)
    truth = np.vstack(angles)
    times = np.arange(len(values)) / rate_hz
    meta = {"subject": subject.name, "glove": "stretch", "synthetic": True}
    rec = Recording(times=times, values=values, channels=STRETCH9_CHANNELS, units="raw",
                    layout="stretch9", rate_hz=rate_hz, labels=tuple(labels), meta=meta)
    return rec, truth


def subject_truth(subject: StretchSubject) -> dict:
    """Ground truth of a subject as a YAML-ready dict (bones in mm, offsets in degrees)."""
    return {"name": subject.name, "hand_length_mm": round(subject.hand_length * 1e3, 3),
            "group": subject.group, "sex": subject.meta.get("sex"),
            "bones_mm": {b: round(float(v) * 1e3, 3)
                         for b, v in zip(BONES, subject.bones, strict=True)},
            "alpha_abd_deg": round(float(np.rad2deg(subject.alpha_abd)), 3),
            "gamma_roll_deg": round(float(np.rad2deg(subject.gamma_roll)), 3),
            "dip_ratio": round(subject.dip_ratio, 4)}


def write_stretch_set(out_dir: str | Path, n_subjects: int = 13, seed: int = 1,
                      free_s: float = 65.0) -> dict:
    """Write ``n_subjects`` synthetic subjects: a session CSV, a test CSV and truth YAML each."""
    import yaml

    from graspsim.glove.recording_io import write_recording

    if n_subjects < 1:
        raise ValueError("n_subjects must be positive")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    subjects = make_stretch_subjects(n_subjects, rng)
    files = 0
    for subj in subjects:
        rec, truth = session_with_truth(subj, rng, free_s=free_s)
        write_recording(rec, out / f"{subj.name}_session.csv")
        with atomic_output(out / f"{subj.name}_session_truth.npz") as tmp:
            np.savez_compressed(tmp, angles=truth, joints=np.asarray(STRETCH_JOINTS))
        test, test_truth = session_with_truth(subj, rng, donnings=1, cycles=0, free_s=free_s)
        write_recording(test, out / f"{subj.name}_test.csv")
        with atomic_output(out / f"{subj.name}_test_truth.npz") as tmp:
            np.savez_compressed(tmp, angles=test_truth, joints=np.asarray(STRETCH_JOINTS))
        (out / f"{subj.name}_truth.yaml").write_text(yaml.safe_dump(subject_truth(subj),
                                                                    sort_keys=False))
        files += 5
    return {"output": str(out), "subjects": n_subjects, "files": files, "seed": seed}


def _small_rotations(rng: np.random.Generator, n: int, std_rad: float) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(rng.normal(0.0, std_rad, (n, 3))).as_matrix()


def mocap_thumb_rotations(subject: StretchSubject, rng: np.random.Generator,
                          noise_deg: float = 0.5, cycles: int = 3,
                          rate_hz: float = sp.RATE_HZ) -> tuple[np.ndarray, np.ndarray]:
    """Motion-capture rotations of the thumb metacarpal (CMC flexion poses) and proximal
    phalanx (MCP flexion poses), each relative to the zero pose, with marker noise (n, 3, 3).
    """
    from graspsim.hands.hand10 import thumb_rotations

    out = []
    for pose in ("thumb_cmc_flex", "thumb_mcp_flex"):
        motion, labels = refinement_motion(rng, cycles, rate_hz)
        q = motion[np.asarray(labels) == pose]
        r_meta, r_prox, _ = thumb_rotations(subject.alpha_abd, subject.gamma_roll, q)
        r0_meta, r0_prox, _ = thumb_rotations(subject.alpha_abd, subject.gamma_roll,
                                              np.zeros((1, N_JOINTS)))
        r_bone = r_meta if pose == "thumb_cmc_flex" else r_prox
        r0 = r0_meta[0] if pose == "thumb_cmc_flex" else r0_prox[0]
        rel = _small_rotations(rng, len(q), np.deg2rad(noise_deg)) @ r_bone @ r0.T
        out.append(rel)
    return out[0], out[1]


def square_tracing_motion(subject: StretchSubject, rng: np.random.Generator,
                          side_mm: float | None = None, strokes_s: float = 3.0,
                          rate_hz: float = sp.RATE_HZ, laps: int = 1,
                          ik_every: int = 4) -> np.ndarray:
    """Joint angles (n, 10) whose true index and thumb tips trace squares (Fig. 5a).

    The index tip traces a square of ``side_mm`` (20 mm for small hands, 25 mm for large)
    in the plane across the finger's motion; the thumb tip traces one of the same size in its
    own workspace; each side is one 3 s stroke. Solved by damped least-squares IK on every
    ``ik_every``-th sample, linearly interpolated between.
    """
    from scipy.optimize import least_squares

    from graspsim.hands.hand10 import fingertip_positions

    side = side_mm if side_mm is not None else (20.0 if subject.group == "small" else 25.0)
    bones = subject.bones * 1e3
    q0 = np.zeros(N_JOINTS)
    for j, deg in {"index.mcp_flex": 45, "index.pip": 45, "middle.mcp_flex": 30,
                   "middle.pip": 30, "thumb.cmc_flex": 20, "thumb.cmc_abd": 25,
                   "thumb.mcp": 25, "thumb.ip": 25}.items():
        q0[_J[j]] = np.deg2rad(deg)
    tips0 = fingertip_positions(bones, subject.alpha_abd, subject.gamma_roll, q0[None],
                                subject.dip_ratio)[0]
    n_side = int(round(strokes_s * rate_hz))
    t = (0.5 - 0.5 * np.cos(np.pi * np.arange(n_side) / n_side))[:, None]
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * side / 2
    path2 = np.vstack([corners[i] + t * (corners[i + 1] - corners[i]) for i in range(4)] * laps)
    lo, hi = np.deg2rad(RANGE_DEG[:, 0]), np.deg2rad(RANGE_DEG[:, 1])
    targets = {"index": (1, [_J[j] for j in ("index.mcp_flex", "index.mcp_abd", "index.pip")],
                         np.array([[0, 1, 0], [0, 0, 1]])),
               "thumb": (0, [_J[j] for j in ("thumb.cmc_flex", "thumb.cmc_abd", "thumb.mcp",
                                             "thumb.ip")], np.array([[0, 1, 0], [1, 0, 0]]))}
    n_all = len(path2)
    keys = np.unique(np.append(np.arange(0, n_all, ik_every), n_all - 1))
    path2 = path2[keys]
    q = np.tile(q0, (len(path2), 1))
    for tip, joints, plane in targets.values():
        cur = q0[joints].copy()
        for k, p2 in enumerate(path2):
            goal = tips0[tip] + p2 @ plane

            def resid(v, k=k, goal=goal, joints=joints, tip=tip):
                qq = q[k].copy()
                qq[joints] = v
                pos = fingertip_positions(bones, subject.alpha_abd, subject.gamma_roll,
                                          qq[None], subject.dip_ratio)[0, tip]
                return np.concatenate([pos - goal, 0.05 * (v - q0[joints])])

            cur = least_squares(resid, cur, bounds=(lo[joints], hi[joints])).x
            q[k, joints] = cur
    full = np.column_stack([np.interp(np.arange(n_all), keys, q[:, j]) for j in range(N_JOINTS)])
    return full + np.deg2rad(0.3) * rng.standard_normal(full.shape)


def grasp_motion(rng: np.random.Generator, trials: int = 1,
                 rate_hz: float = sp.RATE_HZ) -> tuple[np.ndarray, tuple[str, ...]]:
    """The CyberGlove synthetic subject's grasp trials as stretch-glove joint angles (rad).

    Thumb rotation drives CMC flexion, thumb-index abduction the CMC abduction; the
    middle-index spread is shared half and half between index and middle abduction. Returns
    angles (n, 10) clipped to the joint ranges and per-frame grasp labels.
    """
    from graspsim.glove.synthetic import make_subject, synthesize_subject_set
    from graspsim.types import CYBERGLOVE22_CHANNELS

    person = make_subject("stretch-grasps", rng)
    recs = synthesize_subject_set(person, trials, rng, rate_hz=rate_hz)
    cal = person.sensor.true_calibration()
    rad = np.vstack([cal.apply(r.values, r.channels) for r in recs])
    c = {name: rad[:, i] for i, name in enumerate(CYBERGLOVE22_CHANNELS)}
    q = np.zeros((len(rad), N_JOINTS))
    for joint, channel in (("thumb.cmc_flex", "thumb.rotation"),
                           ("thumb.cmc_abd", "thumb_index.abduction"), ("thumb.mcp", "thumb.mcp"),
                           ("thumb.ip", "thumb.ip"), ("index.mcp_flex", "index.mcp"),
                           ("index.pip", "index.pip"), ("middle.mcp_flex", "middle.mcp"),
                           ("middle.pip", "middle.pip")):
        q[:, _J[joint]] = c[channel]
    q[:, _J["index.mcp_abd"]] = 0.5 * c["middle_index.abduction"]
    q[:, _J["middle.mcp_abd"]] = -0.5 * c["middle_index.abduction"]
    lo, hi = np.deg2rad(RANGE_DEG[:, 0]), np.deg2rad(RANGE_DEG[:, 1])
    labels = tuple(label for r in recs for label in r.labels)
    return np.clip(q, lo, hi), labels
