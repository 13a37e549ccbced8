"""Stage 1 of the grasp search in numpy: place, cast, auto-grasp and score a batch of candidates.

No physics engine: the hand's links come from batched forward kinematics
(``hands/kinematics.py``), its collision shapes are spheres (``hands/collision.py``) and the
object is a signed distance field (``scene/distance.py``); the table is the plane z = 0.
For a batch of candidates x (see ``sim/search.py``) the pre-shaped hand starts ``cast_back``
behind the prior palm pose on its (tilted, shifted) approach line and moves along it until it
first touches the object or the table: the table by a closed form, the object by sphere
tracing (each step moves the hand by its clearance, a lower bound, so it never passes through
the object). It is backed off by ``x[5]``. Each moving finger then closes alone along its
pre-shape -> closed line, in ``close_steps`` coarse steps and ``bisect_steps`` bisections, until
its links come within ``contact_distance`` of the object (GraspIt's auto-grasp; fingers move
independently, so all fingers of all candidates close in the same passes). The contacts (one per
collision shape within the contact distance: the surface point under the shape and the field's
normal) are scored with the epsilon metric of ``sim/quality.py`` plus the named terms of
``SCORE_TERMS``, each weighted by a ``SearchConfig`` field. A candidate that cannot be placed
carries a ``reason`` instead of a score.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import SimulationError
from graspsim.hands.collision import hand_collision_model
from graspsim.hands.kinematics import HandKinematics
from graspsim.pmd.posture_space import PostureSpace, posture_space
from graspsim.scene.distance import ObjectDistanceField
from graspsim.sim.closure import (
    epsilon_upper_bounds,
    exact_epsilon,
    refined_upper_bounds,
    separation_bounds,
)
from graspsim.sim.planner import GraspPlan, default_postures, moving_fingers
from graspsim.sim.quality import contact_wrenches
from graspsim.sim.search_config import SearchConfig

POSE_DIMS = 6
PRECISION = ("chuck", "lateral_pinch")

#: score terms: name -> (the SearchConfig weight field, sign in the score)
SCORE_TERMS: dict[str, tuple[str, float]] = {
    "epsilon": ("weight_epsilon", 1.0),  # epsilon of the contacts (0 without force closure)
    "force_closure": ("weight_force_closure", 1.0),  # 1 with force closure
    "contacts": ("weight_contacts", 1.0),  # fingers that touch
    "gap": ("weight_gap", -1.0),  # m: summed distance of the fingers that do not touch
    "penetration": ("weight_penetration", -1.0),  # m: deepest contact inside the object
    "joint_limit": ("weight_joint_limit", -1.0),  # 1 when a joint ends within limit_margin
    "back_off": ("weight_back_off", -1.0),  # m the hand was backed off after the cast
}

#: levels of the bound refinement (closure.refined_upper_bounds) before a hull: 3 rather than
#: its default 6 ran stage 1 1.1-1.25x faster on power grasps (more hulls, fewer refinement
#: steps; the bound only decides which candidates get the hull, not the exact top)
REFINE_LEVELS = 3

#: factor of the over-relaxed sphere-tracing steps of the approach cast (1: plain steps)
CAST_RELAXATION = 1.6

#: why a candidate was rejected
REJECT_START_OBJECT = "collides with the object at the start of the cast"
REJECT_START_TABLE = "collides with the table at the start of the cast"
REJECT_CLOSED_TABLE = "collides with the table once the fingers close"


@dataclass
class Candidate:
    """One stage-1 candidate: its x, score terms and plan, or the reason it was rejected.

    ``source`` is ``search`` for a searched candidate and ``rule`` for the rule's own plan
    (which has no x, no terms and no stage-1 score).
    """

    x: np.ndarray | None
    score: float
    epsilon: float
    touching: tuple[str, ...]
    plan: GraspPlan | None
    terms: dict[str, float] = field(default_factory=dict)
    reason: str | None = None
    source: str = "search"  # search, rule, or the label of a plan given to stage 2 (library)
    #: full joint vector (hand.joint_names) where the auto-grasp stopped (None when rejected
    #: before it closed the fingers); with the plan's palm pose, the placement scored
    posture: np.ndarray | None = None
    #: the palm pose (xyz, quaternion xyzw) where the auto-grasp closed (None if it did not)
    palm: tuple[np.ndarray, np.ndarray] | None = None
    #: True while score, epsilon and the epsilon terms are upper bounds (the exact 6-D hull
    #: is computed, by BatchScorer.settle, only for candidates that could rank in the top)
    bounded: bool = False
    tightened: bool = False  # the bound was lowered by BatchScorer.tighten
    #: the primitive wrenches of a bounded candidate's contacts (dropped once settled)
    wrenches: np.ndarray | None = field(default=None, repr=False, compare=False)
    success: float = -1.0  # stage-2 success rate (-1: not verified)
    outcomes: list = field(default_factory=list)

    @property
    def rank(self) -> tuple:
        """Sort key, best last: accepted before rejected, then score, then epsilon."""
        return (self.reason is None and self.source == "search", self.score, self.epsilon)


def posture_basis(hand, m: int) -> np.ndarray:
    """(m, J_independent) posture directions scaled by their spread (radians).

    A synergy hand's own motor directions, one step a quarter of the motor's range (as the
    ``joints`` space steps its joints): what it can move, and nothing it cannot, so every
    motor is searched on its own (the principal components of its designed postures, the
    fallback below, move the thumb's motor only together with the fingers'). Otherwise the
    hand's PMD basis when ``pmd/`` sits beside its hand.yaml, else the principal components
    of the pre-shape and closed postures of its grasp types.
    """
    syn = getattr(hand, "synergies", None)
    if syn is not None:
        k = min(m, len(syn.names))
        return syn.matrix[:k] * ((syn.upper - syn.lower)[:k, None] / 4.0)
    folder = Path(hand.source).parent / "pmd"
    if (folder / "manifest.json").exists():
        from graspsim.pmd.basis import load_basis

        basis = load_basis(folder)
        if tuple(basis.joint_names) == tuple(hand.independent_joints):
            k = min(m, basis.dim)
            return basis.components[:k] * basis.score_std[:k, None]
    rows = []
    names = hand.independent_joints
    for g in hand.grasps.values():
        for posture in (g.preshape, g.closed):
            rows.append([float(posture.get(n, 0.0)) for n in names])
    data = np.array(rows)
    data = data - data.mean(axis=0)
    _, s, vt = np.linalg.svd(data, full_matrices=False)
    k = min(m, len(s))
    return vt[:k] * (s[:k, None] / np.sqrt(max(len(rows) - 1, 1)))


def finger_links(hand) -> list[set[str]]:
    """Per finger, the links its joints move (each joint's child and that child's fixed links)."""
    children: dict[str, list[str]] = {}
    for j in hand.all_joints:
        if j.type == "fixed":
            children.setdefault(j.parent, []).append(j.child)
    out = []
    for f in hand.fingers:
        links = set()
        for jn in f.joints:
            stack = [hand.joint(jn).child]
            while stack:
                link = stack.pop()
                links.add(link)
                stack.extend(children.get(link, ()))
        out.append(links)
    return out


class BatchScorer:
    """Stage 1 for one (hand, object, grasp type) around a prior plan; scores batches of x."""

    def __init__(self, hand, obj, grasp_type: str, config: SearchConfig, prior: GraspPlan,
                 friction: float, space: PostureSpace | None = None, object_pose=None,
                 centre: tuple[dict, dict] | None = None):
        self.hand, self.obj, self.grasp_type, self.cfg = hand, obj, grasp_type, config
        self.prior, self.friction = prior, float(friction)
        # the postures searched around: the grasp type's, or ``centre`` (a glove grasp's)
        pre, closed = centre if centre is not None else default_postures(hand, grasp_type)
        names = hand.independent_joints
        self.pre0 = np.array([pre.get(n, 0.0) for n in names])
        self.closed0 = np.array([closed.get(n, 0.0) for n in names])
        if space is None and config.posture_space != "rule":
            space = posture_space(hand, config.posture_space)
        if space is not None and tuple(space.joint_names) != tuple(names):
            raise SimulationError(f"posture space {space.label} is not over the independent "
                                  f"joints of {hand.name}")
        if space is not None and config.space_origin == "grasp":
            # through the grasp type's pre-shape: add its part off the space to the origin
            off = self.pre0 - (space.origin + space.coordinates(self.pre0) @ space.directions)
            space = dataclasses.replace(space, origin=space.origin + off,
                                        label=f"{space.label}@grasp")
        self.space = space
        if space is None:
            self.basis = posture_basis(hand, config.synergy_dims)
            self.dims = POSE_DIMS + len(self.basis)
        else:
            self.basis = np.zeros((0, len(names)))
            self.q_pre0 = space.clip(space.coordinates(self.pre0))
            self.q_closed0 = space.clip(space.coordinates(self.closed0))
            self.dims = POSE_DIMS + space.dim
        #: the grasp type's own closing motion (closed − pre-shape, independent joints)
        self.closing_motion = self.closed0 - self.pre0
        ind = [hand.joint_names.index(n) for n in names]
        self._ind = np.array(ind, dtype=int)
        self._lo, self._hi = hand.lower[self._ind], hand.upper[self._ind]
        # geometry
        self.kin = HandKinematics(hand)
        self.model = hand_collision_model(hand)
        self.field = ObjectDistanceField(obj, object_pose)
        xyz, quat = object_pose if object_pose is not None else obj.rest_pose
        self.com = Rotation.from_quat(quat).apply(np.asarray(obj.com)) + np.asarray(xyz)
        self._palm_from_link = np.linalg.inv(self.kin.palm_frame())
        self._model_links = np.array([self.kin.link_names.index(n)
                                      for n in self.model.link_names], dtype=int)
        moving = moving_fingers(hand, pre, closed)
        self.fingers = [hand.fingers[k] for k in moving]
        links_of = finger_links(hand)
        link_index = {n: i for i, n in enumerate(self.model.link_names)}
        self._finger_joints = [np.array([hand.joint_names.index(j) for j in f.joints
                                         if j in hand.joint_names], dtype=int)
                               for f in self.fingers]
        self._finger_clusters = []
        for k in moving:
            lids = [link_index[n] for n in links_of[k]]
            self._finger_clusters.append(np.nonzero(np.isin(self.model.cluster_link, lids))[0])
        sizes = np.array([len(c) for c in self._finger_clusters])
        self._fc = np.concatenate(self._finger_clusters).astype(int)
        self._fc_has = sizes > 0
        self._fc_start = (np.cumsum(sizes) - sizes)[self._fc_has]
        self._exact_below = config.contact_distance + 0.001
        self.evaluations = 0

    # ---------------------------------------------------------------- candidate -> pose
    def coordinates(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Pre-shape and closed coordinates of candidates in the posture space (box-clipped);
        closed is None with ``closing: hand`` (the closed posture is not a point of the space).
        """
        if self.space is None:
            raise SimulationError("posture_space rule has no coordinates (offsets only)")
        a = self.space.scale * np.asarray(x, dtype=float)[..., POSE_DIMS:]
        if self.cfg.closing == "hand":  # the amplitudes are the pre-shape's (eigengrasps)
            return self.space.clip(self.q_pre0 + a), None
        return self.space.clip(self.q_pre0 + 0.5 * a), self.space.clip(self.q_closed0 + a)

    def postures(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pre-shape and closed postures (independent joints) of candidates (..., dims)."""
        x = np.asarray(x, dtype=float)
        if self.space is not None:
            q_pre, q_closed = self.coordinates(x)
            pre = self.space.posture(q_pre)
            if q_closed is None:  # the grasp type's own closing motion from the pre-shape
                return pre, np.clip(pre + self.closing_motion, self._lo, self._hi)
            return pre, self.space.posture(q_closed)
        delta = x[..., POSE_DIMS:] @ self.basis if len(self.basis) else 0.0
        pre = np.clip(self.pre0 + 0.5 * delta, self._lo, self._hi)
        closed = np.clip(self.closed0 + delta, self._lo, self._hi)
        return pre, closed

    def orientation(self, x: np.ndarray):
        """Palm rotations (N, 3, 3), approach directions (N, 3) and the two tilt axes."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        d = np.asarray(self.prior.approach, float)
        u1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
        u1 /= np.linalg.norm(u1)
        u2 = np.cross(d, u1)
        tilt = Rotation.from_rotvec(x[:, :1] * u1 + x[:, 1:2] * u2)
        d2 = tilt.apply(d)
        rot = (Rotation.from_rotvec(x[:, 2:3] * d2) * tilt
               * Rotation.from_quat(self.prior.palm_orientation))
        return rot.as_matrix(), d2, u1, u2

    # ---------------------------------------------------------------- geometry queries
    def link_frames(self, rot, pos, q) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (N, L, 3, 3) and origins (N, L, 3) of every link."""
        inv = self._palm_from_link
        r_world = rot @ inv[:3, :3]  # world from the palm link
        t_world = pos + rot @ inv[:3, 3]
        r_link, t_link = self.kin.link_frames(q, root=(r_world, t_world))
        return r_link[:, self._model_links], t_link[:, self._model_links]

    def _sphere_field(self, p: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Object distance of sphere centres: exact while the sphere is within the contact
        distance (and 1 mm), a lower bound beyond (enough for culling and the cast's steps)."""
        return self.field.distance(p, exact_below=radii + self._exact_below)

    def _spheres(self, frames, rows, clusters, offset, value, want_points: bool):
        """Per (row, cluster) pair: min over the cluster's spheres of value(centre) - radius."""
        m = self.model
        r, t = frames
        starts = m.cluster_start[clusters]
        counts = m.cluster_start[clusters + 1] - starts
        seg = np.cumsum(counts) - counts
        rep = np.repeat(rows, counts)
        sph = np.repeat(starts - seg, counts) + np.arange(counts.sum())
        li = m.link[sph]
        p = np.einsum("kij,kj->ki", r[rep, li], m.centres[sph]) + t[rep, li]
        if offset is not None:
            p = p + offset[rep]
        d = value(p, m.radii[sph]) - m.radii[sph]  # a lower bound where far
        mins = np.minimum.reduceat(d, seg)
        if not want_points:
            return mins, None
        order = np.lexsort((d, np.repeat(np.arange(len(rows)), counts)))
        return mins, sph[order[seg]]

    def clearance(self, frames, clusters: np.ndarray, offset=None, cull: float = 0.01,
                  want_points: bool = False):
        """Object clearance (N, len(clusters)) of clusters: exact below ``cull``, else a
        lower bound (the cluster's bounding sphere). ``offset`` (N, 3) shifts the whole hand.

        With ``want_points``, also each cluster's closest sphere (-1 where culled).
        """
        m = self.model
        r, t = frames
        lk = m.cluster_link[clusters]
        bc = np.einsum("nkij,kj->nki", r[:, lk], m.cluster_centres[clusters]) + t[:, lk]
        if offset is not None:
            bc = bc + offset[:, None, :]
        out = self.field.distance(bc, exact_below=0.0) - m.cluster_radii[clusters]
        closest = np.full(out.shape, -1, dtype=int)
        rows, cols = np.nonzero(out < cull)
        if len(rows):
            mins, idx = self._spheres(frames, rows, clusters[cols], offset, self._sphere_field,
                                      want_points)
            out[rows, cols] = mins
            if want_points:
                closest[rows, cols] = idx
        return (out, closest) if want_points else out

    def finger_clearance(self, rot, pos, q, cull: float = 0.01) -> np.ndarray:
        """Object clearance (N, moving fingers) of each moving finger's links for palm
        rotations (N, 3, 3), positions (N, 3) and full postures (N, J); exact within the
        contact distance (and 1 mm), else a lower bound (inf: a finger without shapes)."""
        frames = self.link_frames(rot, pos, q)
        c = self.clearance(frames, self._fc, cull=cull)
        out = np.full((len(pos), len(self.fingers)), np.inf)
        out[:, self._fc_has] = np.minimum.reduceat(c, self._fc_start, axis=1)
        return out

    def table_clearance(self, frames) -> np.ndarray:
        """Lowest sphere bottom above the table plane z = 0 (N,)."""
        m = self.model
        r, t = frames
        lk = m.cluster_link
        z = np.einsum("nkj,kj->nk", r[:, lk, 2, :], m.cluster_centres) + t[:, lk, 2]
        lo, hi = z - m.cluster_radii, z + m.cluster_radii
        rows, cols = np.nonzero(lo <= hi.min(axis=1, keepdims=True))
        mins, _ = self._spheres(frames, rows, cols, None, lambda p, r: p[:, 2], False)
        out = np.full(len(t), np.inf)
        np.minimum.at(out, rows, mins)
        return out

    def start(self, xs: np.ndarray):
        """Where each candidate's cast starts: palm rotations (N, 3, 3) and positions (N, 3),
        approach directions (N, 3), and the full pre-shape and closed postures (N, J)."""
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        pre, closed = self.postures(xs)
        rot, d, u1, u2 = self.orientation(xs)
        line = self.prior.palm_position + xs[:, 3:4] * u1 + xs[:, 4:5] * u2
        return (rot, line - d * self.cfg.cast_back, d, self.hand.expand(pre),
                self.hand.expand(closed))

    # ---------------------------------------------------------------- batch evaluation
    def evaluate(self, xs: np.ndarray) -> list[Candidate]:
        """Score a batch of candidates (N, dims); same inputs, same outputs."""
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        n = len(xs)
        self.evaluations += n
        rot, start, d, q_pre, q_closed = self.start(xs)
        reasons: list[str | None] = [None] * n
        frames = self.link_frames(rot, start, q_pre)
        every = np.arange(len(self.model.cluster_shape))
        c_obj = self.clearance(frames, every).min(axis=1)
        bottom = self.table_clearance(frames)
        for i in range(n):
            if c_obj[i] < 0:
                reasons[i] = REJECT_START_OBJECT
            elif bottom[i] < 0:
                reasons[i] = REJECT_START_TABLE
        travel = self._cast(frames, d, c_obj, bottom, np.array([r is None for r in reasons]))
        back = np.maximum(xs[:, 5], 0.0)
        palm = start + d * np.maximum(0.0, travel - back)[:, None]
        # auto-grasp: every finger of every candidate closes in the same passes
        ok = np.array([r is None for r in reasons])
        s_end, touched, gaps = self._auto_grasp(rot[ok], palm[ok], q_pre[ok], q_closed[ok])
        return self._finish(xs, reasons, ok, s_end, touched, gaps, rot, palm, d, q_pre,
                            q_closed)

    def _finish(self, xs, reasons, ok, s_end, touched, gaps, rot, palm, d, q_pre,
                q_closed) -> list[Candidate]:
        """Candidates of a batch once the fingers closed: table check, contacts, terms."""
        n = len(xs)
        out: list[Candidate] = []
        ok_index = np.cumsum(ok) - 1
        rows = np.array([i for i in range(n) if reasons[i] is None], dtype=int)
        final_q = {}
        if len(rows):
            qf = q_pre[rows].copy()
            k_rows = ok_index[rows]
            a, b = q_pre[rows], q_closed[rows]
            for f, ids in enumerate(self._finger_joints):
                qf[:, ids] += s_end[k_rows, f, None] * (b[:, ids] - a[:, ids])
            final_q = dict(zip(rows.tolist(), qf, strict=True))
            ff = self.link_frames(rot[rows], palm[rows], qf)
            table = self.table_clearance(ff)
            contact_c, contact_s = self._contacts(ff)
            bounds, wrench_sets = self._wrench_sets(contact_c, contact_s)
            quats = Rotation.from_matrix(rot).as_quat()
            # the geometric terms of every placed candidate at once
            within = contact_c < self.cfg.contact_distance
            margin = np.minimum(qf - self.hand.lower, self.hand.upper - qf).min(axis=1)
            depth = np.where(within, -contact_c, -np.inf).max(axis=1)
            batch_terms = {
                "gap": np.where(touched[k_rows], 0.0, gaps[k_rows]).sum(axis=1),
                "penetration": np.where(within.any(axis=1), np.maximum(depth, 0.0), 0.0),
                "joint_limit": (margin < self.cfg.limit_margin).astype(float),
            }
        if len(rows):
            scored = self._batch_scored(xs[rows], touched[k_rows], s_end[k_rows], bounds,
                                        batch_terms, q_pre[rows], q_closed[rows])
        for i in range(n):
            if reasons[i] is not None:
                out.append(self._rejected(xs[i], reasons[i], ()))
                continue
            k = ok_index[i]
            j = int(np.searchsorted(rows, i))
            names = tuple(self.fingers[f].name for f in range(len(self.fingers)) if touched[k, f])
            if table[j] < 0:
                c = self._rejected(xs[i], REJECT_CLOSED_TABLE, names, final_q[i])
                c.palm = (palm[i].copy(), quats[i].copy())
                out.append(c)
                continue
            out.append(self._candidate(xs[i], names, scored, j, wrench_sets[j], final_q[i],
                                       quats[i], palm[i], d[i]))
        return out

    def _cast(self, frames, d, clearance, bottom, active) -> np.ndarray:
        """How far (N,) each pre-shaped hand moves along d before it touches the object or
        the table: the table by a closed form, the object by over-relaxed sphere tracing.

        A step of the hand's clearance c (a lower bound) never passes through the object; a
        longer step ``CAST_RELAXATION * c`` is kept when the clearances at both ends still
        cover it (c + c_new >= step), else the hand steps back to plain steps of c.
        """
        cfg = self.cfg
        n = len(d)
        total = cfg.cast_back + cfg.cast_ahead
        down = -d[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t_table = np.where(down > 1e-9, bottom / np.maximum(down, 1e-9), np.inf)
        limit = np.minimum(total, np.maximum(t_table - cfg.cast_tolerance, 0.0))
        travel = np.zeros(n)
        active = active & (clearance >= cfg.cast_tolerance) & (limit > 0)
        clearance = clearance.copy()
        omega = np.full(n, CAST_RELAXATION)
        every = np.arange(len(self.model.cluster_shape))
        for _ in range(cfg.cast_iterations):
            idx = np.nonzero(active)[0]
            if not len(idx):
                break
            step = np.minimum(omega[idx] * clearance[idx], limit[idx] - travel[idx])
            sub = (frames[0][idx], frames[1][idx])
            new = self.clearance(sub, every,
                                 offset=(travel[idx] + step)[:, None] * d[idx]).min(axis=1)
            covered = clearance[idx] + new >= step
            keep = idx[covered]
            travel[keep] += step[covered]
            clearance[keep] = new[covered]
            omega[idx[~covered]] = 1.0  # the relaxed step was not safe: plain steps from now
            active[keep[(clearance[keep] < cfg.cast_tolerance)
                        | (travel[keep] >= limit[keep] - 1e-12)]] = False
        return travel

    def _auto_grasp(self, rot, palm, q_pre, q_closed):
        """Per candidate and moving finger: closing fraction, touched flag, gap (m)."""
        cfg = self.cfg
        n, nf = len(palm), len(self.fingers)
        s_lo, s_hi = np.zeros((n, nf)), np.ones((n, nf))
        touched = np.zeros((n, nf), dtype=bool)
        gaps = np.zeros((n, nf))
        if n == 0:
            return s_lo, touched, gaps

        def clearance(s, rows, cull=cfg.contact_distance):
            """Finger clearances (n, fingers) at closing fractions s; only ``rows`` measured
            (the others read inf)."""
            out = np.full((n, nf), np.inf)
            if not len(rows):
                return out
            a, b = q_pre[rows], q_closed[rows]
            q = a.copy()
            for f, ids in enumerate(self._finger_joints):
                q[:, ids] = a[:, ids] + s[rows, f, None] * (b[:, ids] - a[:, ids])
            out[rows] = self.finger_clearance(rot[rows], palm[rows], q, cull)
            return out

        # the coarse steps of every finger of every candidate in one pass (fingers close
        # independently, so each step's clearance needs nothing from the step before)
        steps = np.linspace(0.0, 1.0, cfg.close_steps + 1)[1:]
        m = len(steps)
        rows = np.tile(np.arange(n), m)
        s_all = np.repeat(steps, n)[:, None] * np.ones(nf)
        a, b = q_pre[rows], q_closed[rows]
        q = a.copy()
        for f, ids in enumerate(self._finger_joints):
            q[:, ids] = a[:, ids] + s_all[:, f, None] * (b[:, ids] - a[:, ids])
        g = np.empty((m * n, nf))
        head = (m - 1) * n  # the last step also measures the gap of fingers that stay open
        if head:
            g[:head] = self.finger_clearance(rot[rows[:head]], palm[rows[:head]], q[:head],
                                             cfg.contact_distance)
        g[head:] = self.finger_clearance(rot, palm, q[head:], 0.05)
        hit = (g < cfg.contact_distance).reshape(m, n, nf)
        touched = hit.any(axis=0)
        first = np.argmax(hit, axis=0)  # (n, nf) index of the first step within reach
        s_hi = np.where(touched, steps[first], 1.0)
        s_lo = np.where(touched & (first > 0), steps[np.maximum(first - 1, 0)], 0.0)
        gaps = np.where(touched, 0.0, np.minimum(g[head:], 0.05))
        rows = np.nonzero(touched.any(axis=1))[0]
        for _ in range(cfg.bisect_steps):
            mid = 0.5 * (s_lo + s_hi)
            g = clearance(np.where(touched, mid, 1.0), rows)
            hit = g < cfg.contact_distance
            s_hi = np.where(touched & hit, mid, s_hi)
            s_lo = np.where(touched & ~hit, mid, s_lo)
        return np.where(touched, s_hi, 1.0), touched, gaps

    def _contacts(self, frames):
        """Per candidate and shape: clearance (exact within the contact distance) and the
        world centre of its closest sphere."""
        m = self.model
        every = np.arange(len(m.cluster_shape))
        c, idx = self.clearance(frames, every, cull=self.cfg.contact_distance, want_points=True)
        n, ns = len(c), m.n_shapes
        best = np.full((n, ns), np.inf)
        where = np.full((n, ns), -1, dtype=int)
        for s in range(ns):
            cols = np.nonzero(m.cluster_shape == s)[0]
            k = np.argmin(c[:, cols], axis=1)
            best[:, s] = c[np.arange(n), cols[k]]
            where[:, s] = idx[np.arange(n), cols[k]]
        r, t = frames
        safe = np.maximum(where, 0)
        li = m.link[safe]
        rows = np.arange(n)[:, None]
        points = np.einsum("nsij,nsj->nsi", r[rows, li], m.centres[safe]) + t[rows, li]
        return best, points

    def _rejected(self, x, reason: str, touching, posture=None) -> Candidate:
        return Candidate(x.copy(), float("-inf"), -1.0, tuple(touching), None, {}, reason,
                         posture=None if posture is None else posture.copy())

    def _wrench_sets(self, clear: np.ndarray, centres: np.ndarray):
        """Per placed candidate: the epsilon bound and the primitive wrenches of its contacts
        (None when the bound certifies no force closure: epsilon -1 without the hull)."""
        cfg = self.cfg
        n = len(clear)
        bounds, sets = np.full(n, -1.0), [None] * n
        rows, shapes = np.nonzero(clear < cfg.contact_distance)
        if not len(rows):
            return bounds, sets
        p = centres[rows, shapes]
        dist, grad = self.field(p)
        points = p - grad * dist[:, None]
        e = cfg.friction_edges
        w = contact_wrenches(points, -grad, self.com, self.obj.max_radius, self.friction,
                             n_edges=e, torsion=cfg.torsion)
        k = len(rows)
        blocks = [w[: k * e].reshape(k, e, 6)]
        if cfg.torsion > 0:  # contact_wrenches lists every cone's edges, then the torsion pairs
            blocks.append(w[k * e:].reshape(2, k, 6).transpose(1, 0, 2))
        per_contact = np.concatenate(blocks, axis=1)  # (K, W, 6), rows sorted by candidate
        width = per_contact.shape[1]
        owners, first, counts = np.unique(rows, return_index=True, return_counts=True)
        flat = per_contact.reshape(-1, 6)
        b = epsilon_upper_bounds(flat, first * width)
        keep = [g for g in range(len(owners)) if counts[g] * width > 6 and b[g] > 1e-9]
        kept = [flat[first[g] * width:(first[g] + counts[g]) * width] for g in keep]
        # the directions away from the hull's nearest point: most grasps without closure
        # are certified here (bound <= 0) rather than by the hull in settle_top
        for g, w, bound in zip(keep, kept, np.minimum(b[keep], separation_bounds(kept)),
                               strict=True):
            if bound > 1e-9:
                bounds[owners[g]] = bound
                sets[owners[g]] = w
        return bounds, sets

    def _batch_scored(self, xs, touched, s_end, bounds, geometric: dict[str, np.ndarray],
                      q_pre, q_closed) -> dict[str, np.ndarray]:
        """Score terms, scores and physics targets of the placed candidates of a batch (rows
        of every argument), each term summed in ``SCORE_TERMS`` order as ``_score`` does."""
        cfg = self.cfg
        epsilon = np.asarray(bounds, dtype=float)  # -1 where no wrench set is kept
        terms = {
            "epsilon": np.maximum(epsilon, 0.0),
            "force_closure": np.where(epsilon > 0, 1.0, 0.0),
            "contacts": touched.sum(axis=1).astype(float),
            "gap": geometric["gap"],
            "penetration": geometric["penetration"],
            "joint_limit": geometric["joint_limit"],
            "back_off": np.maximum(xs[:, 5], 0.0),
        }
        score = np.zeros(len(xs))
        for t, (w, sign) in SCORE_TERMS.items():
            score = score + sign * getattr(cfg, w) * terms[t]
        # physics targets: past the contact along each finger's line; a finger that never
        # touches closes to the end in a wrap and stays at its pre-shape in a precision grasp
        # (closing it would only push the light object out of the fingers that hold it)
        target = q_pre.copy()
        free = 0.0 if self.grasp_type in PRECISION else 1.0
        for f, ids in enumerate(self._finger_joints):
            frac = np.where(touched[:, f], np.minimum(1.0, s_end[:, f] + cfg.closed_margin),
                            free)[:, None]
            target[:, ids] = q_pre[:, ids] + frac * (q_closed[:, ids] - q_pre[:, ids])
        return {"epsilon": epsilon, "terms": terms, "score": score,
                "preshape": q_pre[:, self._ind].tolist(), "target": target[:, self._ind].tolist()}

    def _candidate(self, x, touching, scored: dict, j: int, wrenches, q_final, quat, palm,
                   d) -> Candidate:
        """Row j of ``_batch_scored`` as a Candidate with its plan."""
        cfg, names = self.cfg, self.hand.independent_joints
        plan = GraspPlan(dict(zip(names, scored["preshape"][j], strict=True)),
                         dict(zip(names, scored["target"][j], strict=True)),
                         palm.copy(), quat.copy(), d.copy(),
                         cfg.standoff, cfg.sweep_time,
                         "force" if self.grasp_type in PRECISION else "position")
        epsilon = float(scored["epsilon"][j])
        terms = {t: float(v[j]) for t, v in scored["terms"].items()}
        return Candidate(x.copy(), float(scored["score"][j]), epsilon, tuple(touching), plan,
                         terms, posture=q_final.copy(),
                         palm=(palm.copy(), plan.palm_orientation.copy()),
                         bounded=wrenches is not None, wrenches=wrenches)

    def _score(self, terms: dict[str, float]) -> float:
        cfg = self.cfg
        return float(sum(sign * getattr(cfg, w) * terms[t] for t, (w, sign) in SCORE_TERMS.items()))

    def settle(self, c: Candidate) -> None:
        """Replace a bounded candidate's epsilon (and score) by the exact hull's."""
        if not c.bounded:
            return
        epsilon = exact_epsilon(c.wrenches)
        c.wrenches = None
        c.epsilon = float(epsilon)
        c.terms["epsilon"] = max(epsilon, 0.0)
        c.terms["force_closure"] = 1.0 if epsilon > 0 else 0.0
        c.score = self._score(c.terms)
        c.bounded = False

    def tighten(self, candidates: list[Candidate]) -> None:
        """Lower bounded candidates' epsilon bounds (and scores) by a local search (batched)."""
        bounds = refined_upper_bounds([c.wrenches for c in candidates], REFINE_LEVELS)
        for c, bound in zip(candidates, bounds, strict=True):
            bound = float(bound)
            if bound <= 1e-9:  # certainly no force closure
                c.wrenches = None
                bound, c.bounded = -1.0, False
            c.epsilon = bound
            c.terms["epsilon"] = max(bound, 0.0)
            c.terms["force_closure"] = 1.0 if bound > 0 else 0.0
            c.score = self._score(c.terms)
            c.tightened = True

    def settle_top(self, candidates: list[Candidate], k: int) -> list[Candidate]:
        """Sort best first, settling bounded candidates until the first k are exact (a
        candidate's bound is tightened first; the hull only if it still ranks in the top).

        The order is ``Candidate.rank``'s, descending and stable (ties keep their order), as
        ``sorted(..., key=rank, reverse=True)`` gives; the keys are read once, and again only
        for the candidates a pass changed."""
        keys = np.array([c.rank for c in candidates], dtype=float).reshape(-1, 3)
        while True:
            order = np.lexsort((-keys[:, 2], -keys[:, 1], -keys[:, 0]))
            top = [int(i) for i in order[:k] if candidates[i].bounded]
            if not top:
                return [candidates[i] for i in order]
            for i in top:
                if candidates[i].tightened:
                    self.settle(candidates[i])
            fresh = [i for i in top if not candidates[i].tightened]
            if fresh:
                self.tighten([candidates[i] for i in fresh])
            for i in top:
                keys[i] = candidates[i].rank
