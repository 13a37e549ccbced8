"""A two-pad pinch rig that measures what a soft-finger contact holds (no hand, no table), in
either engine (the MuJoCo rig uses the contact protocol of the MuJoCo world).

Pad A is a fixed sphere; pad B is a sphere on a prismatic slider pressed toward A by a
velocity motor whose force is capped at ``normal_force``, so at rest the plate between them
is squeezed by exactly that force. Gravity is off. A torque about the pinch axis (or a
tangential force across it) is ramped on the plate until it slips: the load at slip onset is
compared with the soft-finger limit ``2 * gamma * N`` (two contacts, torsional coefficient
``gamma`` in metres) or the Coulomb limit ``2 * mu * N``.

pybullet combines two bodies' coefficients as ``mu = mu_a * mu_b`` (lateral) and
``gamma = s_a * mu_b + s_b * mu_a`` (spinning): ``combined_spinning`` states it and the rig's
tests check it against the motion.
"""

from __future__ import annotations

from dataclasses import dataclass

from graspsim.sim.bullet import pinch_slip_load
from graspsim.sim.engine import DEFAULT_ENGINE, check_engine


def combined_lateral(mu_a: float, mu_b: float) -> float:
    """pybullet's combined lateral friction coefficient of two bodies."""
    return mu_a * mu_b


def combined_spinning(s_a: float, mu_a: float, s_b: float, mu_b: float) -> float:
    """pybullet's combined torsional friction (m) of two bodies (spinning s, lateral mu)."""
    return s_a * mu_b + s_b * mu_a


@dataclass(frozen=True)
class PinchRig:
    """Pad and plate properties of one rig (SI units)."""

    normal_force: float = 5.0
    pad_radius: float = 0.008
    pad_friction: float = 1.0
    pad_spinning: float = 0.0025
    plate_friction: float = 0.8
    plate_spinning: float = 0.0
    plate_size: tuple[float, float, float] = (0.004, 0.04, 0.04)  # thin along the pinch axis x
    plate_mass: float = 0.03
    timestep: float = 1.0 / 240.0
    solver_iterations: int = 50

    def slip_load(self, load: str, rate: float, max_time: float = 4.0,
                  slip_speed: float | None = None, hold: float = 0.0,
                  engine: str = DEFAULT_ENGINE) -> float:
        """Ramp a ``torque`` (N m/s) about the pinch axis or a ``force`` (N/s) across it, in
        the named engine, optionally holding a constant load of the other kind (``hold``: N
        under a torque ramp, N m under a force ramp) from the start.

        Returns the load at which the plate starts to move (angular speed above 0.5 rad/s,
        or linear speed above 0.02 m/s); ``inf`` if it never slips within ``max_time``.
        """
        if load not in ("torque", "force"):
            raise ValueError(f"load must be 'torque' or 'force', got {load!r}")
        spin = 0.5 if slip_speed is None else slip_speed
        slide = 0.02 if slip_speed is None else slip_speed
        if check_engine(engine) == "mujoco":
            from graspsim.sim.mujoco_world import pinch_slip_load as mujoco_slip_load

            return mujoco_slip_load(self, load, rate, max_time, spin, slide, hold)
        return pinch_slip_load(self, load, rate, max_time, spin, slide, hold)

    def torsion_limit(self) -> float:
        """Soft-finger limit (N m): two contacts of combined torsional friction times N."""
        gamma = combined_spinning(self.pad_spinning, self.pad_friction, self.plate_spinning,
                                  self.plate_friction)
        return 2.0 * gamma * self.normal_force

    def tangential_limit(self) -> float:
        """Coulomb limit (N) of the two contacts against a tangential load."""
        return 2.0 * combined_lateral(self.pad_friction, self.plate_friction) * self.normal_force
