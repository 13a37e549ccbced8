"""The grasp search's settings: budgets, geometry of stage 1 and the weights of its score terms."""

from __future__ import annotations

from dataclasses import dataclass

from graspsim.errors import GraspSimError
from graspsim.pmd.posture_space import parse_posture_space

#: SearchConfig.closing: the hand's own closing motion, or a closed posture in the space
CLOSINGS = ("hand", "space")


@dataclass(frozen=True)
class SearchConfig:
    """Budgets, geometry settings and score weights of the search (SI units)."""

    budget: int = 480  # stage-1 candidates
    population: int = 48
    elite_fraction: float = 0.15
    synergy_dims: int = 3
    top_k: int = 4  # stage-2 candidates
    seeds: int = 4  # stage-2 seeds per candidate
    contact_distance: float = 0.002  # m: a finger this close to the surface touches
    close_steps: int = 8  # coarse steps of a finger's closing line, then bisection
    bisect_steps: int = 3
    cast_iterations: int = 24  # sphere-tracing steps of the approach cast at most
    cast_tolerance: float = 0.0002  # m: the cast stops this close to the object or table
    cast_back: float = 0.15  # m the cast starts behind the prior palm position
    cast_ahead: float = 0.06  # m it may go beyond it
    closed_margin: float = 0.25  # fraction of the closing line the physics target goes past contact
    torsion: float = 0.0034  # m, soft-finger coefficient used in the epsilon (sim/world.py)
    #: edges of each linearised friction cone in the epsilon: 4 (a pyramid) ranks grasps as 8
    #: does (Spearman 0.98 on random grasps, tests/sim/test_closure.py) at 0.83 of its value
    #: and a third of the 6-D hull's time, which dominates stage 1 on wrap grasps
    friction_edges: int = 4
    limit_margin: float = 0.02  # rad: a joint ending closer to a limit counts in joint_limit
    standoff: float = 0.05  # m the physics approach starts back
    sweep_time: float = 0.5  # s the physics close sweeps the targets (GraspPlan.sweep_time)
    include_rule: bool = True  # verify the rule-based plan (sim/planner.py) in stage 2 as well
    #: stage 2 verifies top_k more distinct candidates, up to this many rounds in all, while
    #: none of those verified holds on at least stage2_target of its seeds (precision grasps
    #: of small objects: one candidate in ten may hold where the first four all slip)
    stage2_rounds: int = 3
    stage2_target: float = 0.5
    #: independent cross-entropy searches of ``budget`` candidates each (Generator.spawn of
    #: the search seed), their rankings interleaved: one search often settles on a region
    #: whose candidates all slip in physics (issue 21: a seed swung cases from 10/10 to 0/10)
    restarts: int = 3
    #: whole searches of a case with the next search seeds (seed, seed + 1, ...) while stage 2
    #: verifies the best below every seed; the best verified is kept (the first on a tie).
    #: One search seed left the bh3 card pinch at 0/4 (0/10 held out), the next at 4/4 (8/10)
    tries: int = 3
    #: rule (offsets along the hand's basis around the rule's postures), joints, pmd:M, eigen:M
    posture_space: str = "rule"
    #: how the fingers close in a posture space (not ``rule``): ``hand`` (GraspIt's eigengrasp
    #: planner, Ciocarlie & Allen, seed 000's ref. [8]): the space holds the searched
    #: pre-shape, and each finger closes from it along the grasp type's own closing motion
    #: (closed − pre-shape of the hand's grasp, in joint space) until it touches; ``space``:
    #: the closed posture is a point of the space too (moved by the amplitudes, the pre-shape
    #: by half), so the closing line lies in the space
    closing: str = "hand"
    #: where a posture space sits: ``space`` (its own origin: the PMD basis's h̄, seed 000);
    #: ``grasp``: translated (not turned) so that it passes through the grasp type's
    #: pre-shape: the same directions and box, the pre-shape's part off the space added
    space_origin: str = "space"
    # weights of the score terms (stage1.SCORE_TERMS; rewards add, penalties subtract)
    weight_epsilon: float = 10.0
    weight_force_closure: float = 1.0
    weight_contacts: float = 0.3
    weight_gap: float = 5.0  # per m
    weight_penetration: float = 10.0  # per m
    weight_joint_limit: float = 0.2
    weight_back_off: float = 0.5  # per m

    def __post_init__(self) -> None:
        if self.posture_space != "rule":
            parse_posture_space(self.posture_space)
        if self.space_origin not in ("space", "grasp"):
            raise GraspSimError(f"space_origin: expected space or grasp, got "
                                f"{self.space_origin!r}")
        if self.closing not in CLOSINGS:
            raise GraspSimError(f"closing: expected one of {', '.join(CLOSINGS)}, "
                                f"got {self.closing!r}")
