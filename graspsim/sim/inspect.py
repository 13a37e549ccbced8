"""Load a hand in PyBullet to check it (DOF, limits, masses, self-collisions); pictures of it
are in graspsim.sim.render."""

from __future__ import annotations

import numpy as np

from graspsim.errors import SimulationError
from graspsim.hands.spec import HandSpec
from graspsim.sim import bullet

#: Penetration (m) beyond which two non-adjacent links count as self-colliding.
SELF_COLLISION_DEPTH = 1e-3


class LoadedHand:
    """A hand loaded with a fixed base at the identity in its own DIRECT client."""

    def __init__(self, hand: HandSpec, client: int | None = None):
        self.hand = hand
        self.client = bullet.connect_direct() if client is None else client
        self._own_client = client is None
        self.body = bullet.load_fixed_urdf(self.client, str(hand.urdf_path),
                                           inertia_from_file=True)
        if self.body < 0:
            raise SimulationError(f"pybullet could not load {hand.urdf_path}")
        self.joint_info = bullet.joint_infos(self.client, self.body)
        self.link_index = {info.child_link: i for i, info in enumerate(self.joint_info)}
        self.link_index[hand.palm_link] = -1
        by_name = {info.name: i for i, info in enumerate(self.joint_info)}
        self.joint_index = [by_name[n] for n in hand.joint_names]

    def close(self) -> None:
        """Disconnect the client if this object opened it."""
        if self._own_client:
            bullet.disconnect(self.client)

    def __enter__(self) -> LoadedHand:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def set_joints(self, q: np.ndarray) -> None:
        """Reset every movable joint (over hand.joint_names) to the given angles."""
        bullet.reset_joints(self.client, self.body, dict(
            zip(self.joint_index, np.asarray(q, dtype=float), strict=False)))

    def joint_state(self, name: str) -> float:
        """Current angle of a movable joint."""
        idx = self.joint_index[self.hand.joint_names.index(name)]
        return bullet.joint_angle(self.client, self.body, idx)

    def link_frames(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """URDF link frames (position, quaternion xyzw) of every link, palm included."""
        out = {self.hand.palm_link: (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))}
        idx = list(range(len(self.joint_info)))
        frames = bullet.link_frames(self.client, self.body, idx)
        for name, i in self.link_index.items():
            if i >= 0:
                out[name] = frames[i]
        return out

    def masses(self) -> dict[str, float]:
        """Mass of each link as PyBullet sees it."""
        return {name: bullet.link_mass(self.client, self.body, i)
                for name, i in self.link_index.items()}

    def self_collisions(self, depth: float = SELF_COLLISION_DEPTH) -> list[tuple[str, str, float]]:
        """Pairs of links that are not parent/child and penetrate deeper than ``depth``."""
        names = {i: n for n, i in self.link_index.items()}
        parent = {self.link_index[j.child]: self.link_index[j.parent] for j in self.hand.all_joints}
        bullet.detect_collisions(self.client)
        found = {}
        ids = sorted(names)
        for a_pos, a in enumerate(ids):
            for b in ids[a_pos + 1:]:
                if parent.get(a) == b or parent.get(b) == a:
                    continue
                worst = bullet.deepest_penetration(self.client, self.body, a, b)
                if worst < -depth:
                    found[(names[a], names[b])] = float(worst)
        return [(a, b, d) for (a, b), d in sorted(found.items())]


def check_hand(hand: HandSpec) -> dict:
    """Load the hand in PyBullet and report DOF, limits, masses and self-collisions."""
    with LoadedHand(hand) as loaded:
        limits = {}
        for name, idx in zip(hand.joint_names, loaded.joint_index, strict=False):
            info = loaded.joint_info[idx]
            limits[name] = [info.lower, info.upper]
        masses = loaded.masses()
        if hand.links is not None:  # a fixed base reports mass 0 in PyBullet: use the spec's
            masses[hand.palm_link] = hand.links[hand.palm_link].mass
        spec_mass = float(sum(masses.values()))
        postures = {"zero": hand.posture("zero")}
        for gtype, g in hand.grasps.items():
            postures[f"{gtype}.preshape"] = hand.expand(g.preshape)
        collisions = {}
        for label, q in postures.items():
            loaded.set_joints(q)
            collisions[label] = [
                {"links": [a, b], "depth_mm": round(-d * 1000, 2)}
                for a, b, d in loaded.self_collisions()
            ]
        return {
            "name": hand.name,
            "urdf": str(hand.urdf_path),
            # actuated DOF: a synergy hand's motors, else its independent joints
            "dof": len(hand.synergies.names) if hand.synergies else len(hand.independent_joints),
            "independent_joints": len(hand.independent_joints),
            "motors": list(hand.synergies.names) if hand.synergies else [],
            "joints": len(hand.joint_names),
            "bullet_joints": len(loaded.joint_info),
            "fingers": [f.name for f in hand.fingers],
            "limits": limits,
            "spec_mass": round(spec_mass, 4),
            "masses": {k: round(v, 5) for k, v in masses.items()},
            "self_collisions": collisions,
        }
