"""Stage 1 (numpy geometry) agrees with PyBullet on what it passes to stage 2.

On random candidates (drawn like the search's first population) of the SAH and the BH3 on a
primitive and on a mesh object, every decision stage 1 takes is checked in a PyBullet world
(``World`` places the hand; ``getClosestPoints`` measures): whether the pre-shaped hand
starts in collision with the object or the table, and, for each placed candidate, which
moving fingers are within the contact distance where the auto-grasp stopped, and that the
closed hand stays off the table. Tolerance: PyBullet distances within ``BAND`` of a decision
threshold are not counted (1e-4 m of float noise and sphere sampling either side), and at most
``ALLOWED`` of the decided cases may disagree.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.bullet import pybullet
from graspsim.sim.search import POSE_SIGMA, SearchConfig, stage1_scorer
from graspsim.sim.stage1 import (
    REJECT_CLOSED_TABLE,
    REJECT_START_OBJECT,
    REJECT_START_TABLE,
    finger_links,
)
from graspsim.sim.world import World

BAND = 0.0003  # m
ALLOWED = 0.05
#: m: 90 % of the fingers' distances near contact agree this well (capsules as sphere chains)
DISTANCE_TOLERANCE = 0.0003
CASES = [("sah", "box_70", "power"), ("sah", "bottle_60", "power"),
         ("bh3", "box_70", "power"), ("bh3", "bottle_60", "power")]


def _distances(world: World, body: int, reach: float) -> dict[str, float]:
    """Closest distance of each hand link to a body (links farther than reach are absent)."""
    out: dict[str, float] = {}
    for p in pybullet.getClosestPoints(world.hand_id, body, reach, physicsClientId=world.client):
        name = world._link_name[p[3]]
        out[name] = min(out.get(name, reach), p[8])
    return out


def _place(world: World, rot: np.ndarray, xyz: np.ndarray, q: np.ndarray) -> None:
    world.teleport_hand(xyz, Rotation.from_matrix(rot).as_quat())
    world.set_joint_positions(q)


@pytest.mark.parametrize("hand_name,obj_name,grasp", CASES)
def test_stage1_decisions_agree_with_pybullet(hand_name, obj_name, grasp):
    cfg = SearchConfig()
    with World() as world:
        hand = load_hand(hand_name)
        world.add_hand(hand)
        world.add_object(load_object(obj_name))
        scorer = stage1_scorer(world, grasp, cfg)
        rng = np.random.default_rng(11)
        sigma = np.concatenate([POSE_SIGMA, np.full(scorer.dims - 6, 0.8)])
        xs = rng.standard_normal((96, scorer.dims)) * sigma
        xs[:, 5] = np.abs(xs[:, 5])
        candidates = scorer.evaluate(xs)
        rot, start, _, q_pre, _ = scorer.start(xs)
        links = finger_links(hand)
        moving = {f.name: links[[g.name for g in hand.fingers].index(f.name)]
                  for f in scorer.fingers}
        decided, wrong, placed, touching, distances = 0, [], 0, 0, []
        for i, c in enumerate(candidates):
            # the start of the cast
            _place(world, rot[i], start[i], q_pre[i])
            obj = min(_distances(world, world.object_id, 0.01).values(), default=0.01)
            table = min(_distances(world, world.table_id, 0.01).values(), default=0.01)
            if abs(obj) > BAND:
                decided += 1
                if (obj < 0) != (c.reason == REJECT_START_OBJECT):
                    wrong.append((i, "start/object", obj, c.reason))
            if obj > BAND and abs(table) > BAND:
                decided += 1
                if (table < 0) != (c.reason == REJECT_START_TABLE):
                    wrong.append((i, "start/table", table, c.reason))
            if c.posture is None:
                continue
            # where the auto-grasp stopped
            placed += 1
            world.teleport_hand(*c.palm)
            world.set_joint_positions(c.posture)
            near = _distances(world, world.object_id, 0.05)
            mine = scorer.finger_clearance(Rotation.from_quat(c.palm[1]).as_matrix()[None],
                                           c.palm[0][None], c.posture[None])[0]
            for f, (name, own) in enumerate(moving.items()):
                gap = min((near[n] for n in own if n in near), default=0.05)
                if gap < cfg.contact_distance + 0.001:  # where stage 1 measures exactly
                    distances.append(mine[f] - gap)
                if abs(gap - cfg.contact_distance) > BAND:
                    decided += 1
                    if (gap < cfg.contact_distance) != (name in c.touching):
                        wrong.append((i, f"touch/{name}", gap, c.touching))
                touching += name in c.touching
            table = min(_distances(world, world.table_id, 0.01).values(), default=0.01)
            if abs(table) > BAND:
                decided += 1
                if (table < 0) != (c.reason == REJECT_CLOSED_TABLE):
                    wrong.append((i, "closed/table", table, c.reason))
        world.reset()
    assert placed >= 10 and touching >= 5 and decided >= 100
    assert len(wrong) <= ALLOWED * decided, wrong
    # the fingers' distances themselves, where they decide a contact
    distances = np.abs(distances)
    assert len(distances) >= 5 and np.percentile(distances, 90) < DISTANCE_TOLERANCE, distances
