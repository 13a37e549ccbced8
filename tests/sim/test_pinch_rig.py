"""The friction law of both engines, measured on the two-pad pinch rig: the load a contact holds
before it slips, alone and with a tangential load held on it (engine_protocol.yaml)."""

import pytest

from graspsim.sim.pinch_rig import PinchRig

pytest.importorskip("mujoco")

ENGINES = ("pybullet", "mujoco")


@pytest.mark.parametrize("engine", ENGINES)
def test_torsion_holds_to_the_soft_finger_limit_in_both_engines(engine):
    """A ramped twist slips within 10 % above 2 * gamma * N in either engine (MuJoCo without
    its no-slip pass creeps past 0.5 rad/s at 0.37 of the limit; with a pyramidal cone 0.22)."""
    rig = PinchRig(normal_force=5.0)
    limit = rig.torsion_limit()
    slip = rig.slip_load("torque", rate=limit / 2.0, engine=engine)
    assert limit <= slip <= 1.1 * limit, (engine, slip / limit)


@pytest.mark.parametrize("engine", ENGINES)
def test_tangential_load_holds_to_mu_n_in_both_engines(engine):
    rig = PinchRig(normal_force=3.0)
    limit = rig.tangential_limit()
    slip = rig.slip_load("force", rate=limit / 2.0, engine=engine)
    assert limit <= slip <= 1.1 * limit, (engine, slip / limit)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("held", [0.5, 0.8])
def test_torsion_holds_to_its_limit_under_a_tangential_load_in_both_engines(engine, held):
    """pybullet bounds sliding and torsion apart: the full twist holds while the contacts carry
    ``held`` of mu N across. MuJoCo's elliptic cone alone shares one budget (the twist slipped
    at sqrt(1 - held^2) of the limit: 0.88 and 0.6); the protocol's friction law matches."""
    rig = PinchRig(normal_force=5.0)
    limit = rig.torsion_limit()
    slip = rig.slip_load("torque", rate=limit / 2.0, hold=held * rig.tangential_limit(),
                         engine=engine)
    assert limit <= slip <= 1.1 * limit, (engine, slip / limit)
