"""Opening a world of a named engine (the one place that chooses between them)."""

from __future__ import annotations

from graspsim.sim.engine import DEFAULT_ENGINE, Engine, PhysicsSettings, check_engine


def open_world(engine: str = DEFAULT_ENGINE, settings: PhysicsSettings | None = None) -> Engine:
    """A new empty world (table only) of the named engine."""
    if check_engine(engine) == "mujoco":
        from graspsim.sim.mujoco_world import MujocoWorld

        return MujocoWorld(settings)
    from graspsim.sim.world import World

    return World(settings)
