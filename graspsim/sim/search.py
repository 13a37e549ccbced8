"""Grasp search: stage 1 kinematic (auto-grasp + epsilon, cross-entropy) and stage 2 physics.

Stage 1 places the hand without stepping physics. A candidate is a vector

    x = (tilt_1, tilt_2, roll, lateral_1, lateral_2, back_off, a_1 .. a_m)

around the rule-based plan of ``sim/planner.py`` (the prior mean, not a constraint): the
approach direction tilted by (tilt_1, tilt_2) rad, the hand rolled about it, the approach
line shifted sideways (m); the hand, pre-shaped, is cast along the approach until it first
touches the object or the table and backed off by ``back_off`` (m). The synergy amplitudes
``a`` move the pre-shape (half as much) and the closed posture along the hand's posture
basis (its PMD basis when it has one, else the PCA of its own grasp postures). Then each
finger closes alone along its pre-shape -> closed line until it touches (GraspIt's
auto-grasp), and the contacts are scored with the epsilon metric of ``sim/quality.py``
(soft-finger torsion included) plus shaping terms that reward fingers in contact and
penalise the gap of fingers that do not touch. The cross-entropy method (explicit Generator)
searches x.

``SearchConfig.posture_space`` chooses what the amplitudes ``a`` move (seed 000 §IV.A):
``rule`` (the default, as the shipped plans were made) offsets the rule's postures along the
basis above; ``joints``, ``pmd:M`` and ``eigen:M`` (``mapping/posture_space.py``) search
inside that space: the rule's pre-shape and closed posture are projected into it (coordinates
held in its box) and ``a`` moves the closed coordinates by ``a`` steps and the pre-shape's
by half, so every pre-shape and closed posture tried is a point of the space (clipped to the
joint limits). Only the auto-grasp's per-finger stop points leave it, as in GraspIt's
eigengrasp planner. Stage 2 runs the best distinct candidates through the full trial protocol on
jittered seeds; the plan is the candidate with the highest success rate (ties: epsilon).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import SimulationError
from graspsim.mapping.posture_space import PostureSpace, parse_posture_space, posture_space
from graspsim.sim.bullet import pybullet
from graspsim.sim.planner import GraspPlan, default_postures, moving_fingers, plan_grasp
from graspsim.sim.quality import grasp_quality
from graspsim.sim.world import World

POSE_DIMS = 6
PRECISION = ("chuck", "lateral_pinch")
#: prior standard deviation of the pose part of x (rad, rad, rad, m, m, m)
POSE_SIGMA = np.array([0.25, 0.25, 0.5, 0.012, 0.012, 0.006])
POSE_LOW = np.array([-0.8, -0.8, -np.pi, -0.04, -0.04, 0.0])
POSE_HIGH = np.array([0.8, 0.8, np.pi, 0.04, 0.04, 0.03])


@dataclass(frozen=True)
class SearchConfig:
    """Budgets and weights of the search (SI units)."""

    budget: int = 480  # stage-1 candidates
    population: int = 48
    elite_fraction: float = 0.15
    synergy_dims: int = 3
    top_k: int = 4  # stage-2 candidates
    seeds: int = 4  # stage-2 seeds per candidate
    contact_distance: float = 0.002  # m: a finger this close to the surface touches
    close_steps: int = 8  # coarse steps of a finger's closing line, then bisection
    bisect_steps: int = 3
    cast_steps: int = 10  # bisection steps of the approach cast
    cast_back: float = 0.15  # m the cast starts behind the prior palm position
    cast_ahead: float = 0.06  # m it may go beyond it
    closed_margin: float = 0.25  # fraction of the closing line the physics target goes past contact
    torsion: float = 0.0034  # m, soft-finger coefficient used in the epsilon (sim/world.py)
    standoff: float = 0.05  # m the physics approach starts back
    sweep_time: float = 0.5  # s the physics close sweeps the targets (GraspPlan.sweep_time)
    include_rule: bool = True  # verify the rule-based plan (sim/planner.py) in stage 2 as well
    #: rule (offsets along the hand's basis around the rule's postures), joints, pmd:M, eigen:M
    posture_space: str = "rule"

    def __post_init__(self) -> None:
        if self.posture_space != "rule":
            parse_posture_space(self.posture_space)


@dataclass
class Candidate:
    """One evaluated stage-1 candidate."""

    x: np.ndarray
    score: float
    epsilon: float
    touching: tuple[str, ...]
    plan: GraspPlan | None
    success: float = -1.0  # stage-2 success rate (-1: not verified)
    outcomes: list = field(default_factory=list)
    source: str = "search"  # "search" (a stage-1 candidate) or "rule" (the prior's own plan)


def posture_basis(hand, m: int) -> np.ndarray:
    """(m, J_independent) posture directions scaled by their spread (radians).

    The hand's PMD basis when ``pmd/`` sits beside its hand.yaml; otherwise the principal
    components of the pre-shape and closed postures of its grasp types.
    """
    folder = Path(hand.source).parent / "pmd"
    if (folder / "manifest.json").exists():
        from graspsim.hands.pmd import load_basis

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


class KinematicScorer:
    """Stage 1 on a World: place, cast, auto-grasp and score candidates (no physics steps)."""

    def __init__(self, world: World, grasp_type: str, config: SearchConfig,
                 space: PostureSpace | None = None, prior: tuple[dict, dict] | None = None):
        self.world, self.grasp_type, self.cfg = world, grasp_type, config
        hand = world.hand
        pre, closed = prior if prior is not None else default_postures(hand, grasp_type)
        world.reset()
        self.prior = plan_grasp(world, grasp_type, pre, closed)
        world.reset()
        names = hand.independent_joints
        self.pre0 = np.array([pre.get(n, 0.0) for n in names])
        self.closed0 = np.array([closed.get(n, 0.0) for n in names])
        if space is None and config.posture_space != "rule":
            space = posture_space(hand, config.posture_space)
        if space is not None and tuple(space.joint_names) != tuple(names):
            raise SimulationError(f"posture space {space.label} is not over the independent "
                                  f"joints of {hand.name}")
        self.space = space
        if space is None:
            self.basis = posture_basis(hand, config.synergy_dims)
            self.dims = POSE_DIMS + len(self.basis)
        else:
            self.basis = np.zeros((0, len(names)))
            self.q_pre0 = space.clip(space.coordinates(self.pre0))
            self.q_closed0 = space.clip(space.coordinates(self.closed0))
            self.dims = POSE_DIMS + space.dim
        self.fingers = [hand.fingers[k] for k in moving_fingers(hand, pre, closed)]
        self._finger_joint_ids = []
        self._finger_links = []
        for f in self.fingers:
            idx = [world.joint_names.index(j) for j in f.joints if j in world.joint_names]
            self._finger_joint_ids.append(idx)
            self._finger_links.append({world._link_index[hand.joint(j).child] for j in f.joints})
        self._lo = np.array([hand.lower[world.joint_names.index(n)] for n in names])
        self._hi = np.array([hand.upper[world.joint_names.index(n)] for n in names])
        rest_xyz, rest_quat = world.object.rest_pose
        self.com = (Rotation.from_quat(rest_quat).apply(np.asarray(world.object.com))
                    + np.asarray(rest_xyz))
        self.evaluations = 0

    # ---------------------------------------------------------------- geometry
    def _call(self, fn, *args, **kw):
        return fn(*args, physicsClientId=self.world.client, **kw)

    def coordinates(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pre-shape and closed coordinates of a candidate in the posture space (box-clipped)."""
        if self.space is None:
            raise SimulationError("posture_space rule has no coordinates (offsets only)")
        a = self.space.scale * np.asarray(x[POSE_DIMS:], dtype=float)
        return self.space.clip(self.q_pre0 + 0.5 * a), self.space.clip(self.q_closed0 + a)

    def postures(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pre-shape and closed posture (independent joints) of a candidate."""
        if self.space is not None:
            q_pre, q_closed = self.coordinates(x)
            return self.space.posture(q_pre), self.space.posture(q_closed)
        delta = x[POSE_DIMS:] @ self.basis if len(self.basis) else 0.0
        pre = np.clip(self.pre0 + 0.5 * delta, self._lo, self._hi)
        closed = np.clip(self.closed0 + delta, self._lo, self._hi)
        return pre, closed

    def orientation(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Palm rotation matrix and approach direction of a candidate."""
        d = np.asarray(self.prior.approach, float)
        u1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
        u1 /= np.linalg.norm(u1)
        u2 = np.cross(d, u1)
        tilt = Rotation.from_rotvec(x[0] * u1 + x[1] * u2)
        d2 = tilt.apply(d)
        rot = (Rotation.from_rotvec(x[2] * d2) * tilt
               * Rotation.from_quat(self.prior.palm_orientation))
        return rot.as_matrix(), d2, u1, u2

    def _touches(self, table: bool = True) -> bool:
        w = self.world
        if self._call(pybullet.getClosestPoints, w.hand_id, w.object_id, 0.0):
            return True
        return table and bool(self._call(pybullet.getClosestPoints, w.hand_id, w.table_id, 0.0))

    def _place(self, xyz, quat) -> None:
        w = self.world
        cx, cq = w._inertial_target(xyz, quat)
        self._call(pybullet.resetBasePositionAndOrientation, w.hand_id, cx, cq)

    def _set_joints(self, ids, values) -> None:
        w = self.world
        for i, v in zip(ids, values, strict=True):
            self._call(pybullet.resetJointState, w.hand_id, w.joint_ids[i], float(v))

    def _finger_gap(self, k: int, distance: float) -> float:
        w = self.world
        pts = self._call(pybullet.getClosestPoints, w.hand_id, w.object_id, distance)
        links = self._finger_links[k]
        gaps = [c[8] for c in pts if c[3] in links]
        return min(gaps) if gaps else distance

    # ---------------------------------------------------------------- one candidate
    def evaluate(self, x: np.ndarray) -> Candidate:
        """Score one candidate (kinematic only; the world's physics state is left as is)."""
        self.evaluations += 1
        cfg, w = self.cfg, self.world
        pre, closed = self.postures(x)
        rot, d, u1, u2 = self.orientation(x)
        quat = Rotation.from_matrix(rot).as_quat()
        line = self.prior.palm_position + x[3] * u1 + x[4] * u2
        q_pre, q_closed = w.hand.expand(pre), w.hand.expand(closed)
        self._set_joints(range(len(w.joint_ids)), q_pre)
        start = line - d * cfg.cast_back
        self._place(start, quat)
        if self._touches():
            return Candidate(x, -10.0, -1.0, (), None)
        lo, hi = 0.0, cfg.cast_back + cfg.cast_ahead
        self._place(line + d * cfg.cast_ahead, quat)
        if self._touches():
            for _ in range(cfg.cast_steps):
                mid = 0.5 * (lo + hi)
                self._place(start + d * mid, quat)
                lo, hi = (lo, mid) if self._touches() else (mid, hi)
            travel = lo
        else:
            travel = hi
        palm = start + d * max(0.0, travel - x[5])
        self._place(palm, quat)
        if self._touches():
            return Candidate(x, -10.0, -1.0, (), None)
        # auto-grasp: each finger alone along its closing line until it touches
        q_final = q_pre.copy()
        touching, gaps, fractions = [], [], []
        for k, ids in enumerate(self._finger_joint_ids):
            a, b = q_pre[ids], q_closed[ids]
            hit = None
            prev = 0.0
            for s in np.linspace(0.0, 1.0, cfg.close_steps + 1)[1:]:
                self._set_joints(ids, a + s * (b - a))
                if self._finger_gap(k, cfg.contact_distance) < cfg.contact_distance:
                    hit = (prev, s)
                    break
                prev = s
            if hit is None:
                s_end = 1.0
                gaps.append(self._finger_gap(k, 0.05))
            else:
                s0, s1 = hit
                for _ in range(cfg.bisect_steps):
                    mid = 0.5 * (s0 + s1)
                    self._set_joints(ids, a + mid * (b - a))
                    if self._finger_gap(k, cfg.contact_distance) < cfg.contact_distance:
                        s1 = mid
                    else:
                        s0 = mid
                s_end = s1
                touching.append(self.fingers[k].name)
            self._set_joints(ids, a + s_end * (b - a))
            q_final[ids] = a + s_end * (b - a)
            fractions.append(s_end if hit is not None else None)
        if self._call(pybullet.getClosestPoints, w.hand_id, w.table_id, 0.0):
            return Candidate(x, -10.0, -1.0, tuple(touching), None)
        pts = self._call(pybullet.getClosestPoints, w.hand_id, w.object_id, cfg.contact_distance)
        epsilon = -1.0
        if pts:
            points = np.array([c[6] for c in pts])
            normals = -np.array([c[7] for c in pts])
            q = grasp_quality(points, normals, self.com, w.object.max_radius,
                              w.object.friction[0] * w.settings.hand_friction,
                              torsion=cfg.torsion)
            epsilon = q.epsilon
        closure = epsilon > 0
        penetration = min([c[8] for c in pts], default=0.0)
        margin = np.minimum(q_final - w.hand.lower, w.hand.upper - q_final).min()
        score = (10.0 * max(epsilon, 0.0) + (1.0 if closure else 0.0) + 0.3 * len(touching)
                 - 5.0 * float(sum(gaps)) + 10.0 * min(penetration, 0.0)
                 - 0.2 * float(margin < 0.02) - 0.5 * float(x[5]))
        # physics targets: past the contact along each finger's line; a finger that never
        # touches closes to the end in a wrap and stays at its pre-shape in a precision grasp
        # (closing it would only push the light object out of the fingers that hold it)
        closed_target = q_pre.copy()
        free = 0.0 if self.grasp_type in PRECISION else 1.0
        for ids, frac in zip(self._finger_joint_ids, fractions, strict=True):
            f = free if frac is None else min(1.0, frac + cfg.closed_margin)
            closed_target[ids] = q_pre[ids] + f * (q_closed[ids] - q_pre[ids])
        names = w.hand.independent_joints
        ind = [w.joint_names.index(n) for n in names]
        plan = GraspPlan({n: float(v) for n, v in zip(names, q_pre[ind], strict=True)},
                         {n: float(v) for n, v in zip(names, closed_target[ind], strict=True)},
                         palm.copy(), np.asarray(quat, float), d.copy(), cfg.standoff,
                         cfg.sweep_time, "force" if self.grasp_type in PRECISION else "position")
        return Candidate(x, float(score), float(epsilon), tuple(touching), plan)


def cross_entropy(scorer: KinematicScorer, rng: np.random.Generator) -> list[Candidate]:
    """Cross-entropy search over x; returns every evaluated candidate, best first."""
    cfg = scorer.cfg
    m = scorer.dims - POSE_DIMS
    mean = np.zeros(scorer.dims)
    sigma = np.concatenate([POSE_SIGMA, np.full(m, 0.8)])
    low = np.concatenate([POSE_LOW, np.full(m, -2.5)])
    high = np.concatenate([POSE_HIGH, np.full(m, 2.5)])
    everything: list[Candidate] = [scorer.evaluate(np.clip(mean, low, high))]  # the prior itself
    n_elite = max(2, int(round(cfg.elite_fraction * cfg.population)))
    while len(everything) < cfg.budget:
        n = min(cfg.population, cfg.budget - len(everything))
        xs = np.clip(mean + sigma * rng.standard_normal((n, scorer.dims)), low, high)
        batch = [scorer.evaluate(x) for x in xs]
        everything.extend(batch)
        elite = sorted(everything, key=lambda c: -c.score)[:n_elite]
        ex = np.array([c.x for c in elite])
        mean = 0.7 * ex.mean(axis=0) + 0.3 * mean
        sigma = np.maximum(0.7 * ex.std(axis=0) + 0.3 * sigma, 0.05 * sigma + 1e-4)
    scorer.world.reset()
    return sorted(everything, key=lambda c: (-c.score, -c.epsilon))


def verify(candidates: list[Candidate], seeds: int, seed: int,
           trial: Callable[[GraspPlan, int], object]) -> list[Candidate]:
    """Stage 2: run each candidate's plan on ``seeds`` seeds through ``trial(plan, seed)``
    (the trial request's door, sim/request.py)."""
    for c in candidates:
        if c.plan is None:
            continue
        c.outcomes = [trial(c.plan, seed * 1000 + s) for s in range(seeds)]
        c.success = sum(r.success for r in c.outcomes) / seeds
    return candidates


def search_grasp(world: World, grasp_type: str, config: SearchConfig | None = None,
                 seed: int = 0, *, trial: Callable[[GraspPlan, int], object],
                 space: PostureSpace | None = None, prior: tuple[dict, dict] | None = None,
                 extra: tuple[tuple[str, GraspPlan], ...] = (),
                 ) -> tuple[Candidate, list[Candidate], dict]:
    """Plan one (hand, object, grasp type): stage 1 then stage 2; same seed, same plan.

    Returns the chosen candidate, the verified ones and statistics (evaluations, seconds).
    ``trial(plan, seed)`` runs one stage-2 trial (the request door). ``space`` overrides
    ``config.posture_space`` with a built space; ``prior`` (pre-shape, closed) replaces the
    grasp type's postures as the search's centre (a glove-mapped grasp); ``extra`` (source,
    plan) pairs compete in stage 2 as they are (a shipped plan of the case). The rule's own
    plan competes in stage 2 only when its postures lie in the space (``rule`` and ``joints``).
    """
    import time

    cfg = config or SearchConfig()
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    scorer = KinematicScorer(world, grasp_type, cfg, space, prior)
    ranked = cross_entropy(scorer, rng)
    t1 = time.perf_counter()
    top: list[Candidate] = []
    for c in ranked:
        if c.plan is None:
            continue
        if any(np.linalg.norm(c.x - t.x) < 1e-6 for t in top):
            continue
        top.append(c)
        if len(top) == cfg.top_k:
            break
    in_space = scorer.space is None or scorer.space.kind == "joints"
    # the rule's own plan competes too: a plan is never worse than it
    if cfg.include_rule and in_space:
        top.append(Candidate(np.zeros(scorer.dims), -np.inf, -1.0, (), scorer.prior,
                             source="rule"))
    for label, plan in extra:
        top.append(Candidate(np.zeros(scorer.dims), -np.inf, -1.0, (), plan, source=label))
    if not top:
        raise SimulationError(f"no collision-free candidate for {world.hand.name} "
                              f"{grasp_type} on {world.object.name}")
    verify(top, cfg.seeds, seed, trial)
    t2 = time.perf_counter()
    best = max(top, key=lambda c: (c.success, c.epsilon, c.score))
    stats = {"evaluations": scorer.evaluations, "stage1_s": t1 - t0, "stage2_s": t2 - t1,
             "candidates_per_s": scorer.evaluations / max(t1 - t0, 1e-9),
             "verified": sum(c.plan is not None for c in top),
             "posture_space": scorer.space.label if scorer.space else "rule"}
    return best, top, stats
