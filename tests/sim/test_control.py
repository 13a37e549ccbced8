"""The palm's lift profile: a trapezoid of speed, bounded acceleration, measured in PyBullet."""

import numpy as np
import pytest

from graspsim.sim import control
from graspsim.sim.request import TrialRequest, TrialRunner
from graspsim.sim.trace import TraceRecorder


@pytest.mark.parametrize("distance, speed, accel", [(0.1, 0.4, 1.0), (0.1, 0.4, 4.0),
                                                    (0.02, 0.4, 1.0), (0.3, 0.2, 50.0)])
def test_ramp_reaches_the_end_at_rest_without_exceeding_speed_or_acceleration(
        distance, speed, accel):
    duration = control.ramp_duration(distance, speed, accel)
    dt = duration / 4000
    t = np.arange(0.0, duration + 10 * dt, dt)
    s = np.array([control.ramp_distance(x, distance, speed, accel) for x in t])
    v, a = np.diff(s) / dt, np.diff(s, 2) / dt**2
    assert s[0] == 0.0 and s[-1] == pytest.approx(distance, abs=1e-9)
    assert np.all(np.diff(s) >= -1e-12)  # never backs up
    assert v.max() <= speed * (1 + 1e-6) and abs(a).max() <= accel * 1.01
    assert v[-20:].max() < 0.02 * speed + accel * 20 * dt  # slows to rest at the end
    if distance >= speed**2 / accel:  # long enough to cruise: reaches full speed
        assert v.max() == pytest.approx(speed, rel=1e-3)


def _lift_palm_z(values):
    """Palm heights, every 2 steps, over the lift of the SAH's shipped key_plate pinch."""
    with TrialRunner() as runner:
        request = TrialRequest.with_values("sah", "key_plate", "lateral_pinch", 0,
                                           plan="library", values=values)
        world = runner.world(request)
        recorder = TraceRecorder(world, every=2)
        result = runner.run(request, observer=recorder.observer())
    trace = recorder.trace()
    start = trace.steps[0] + sum(p.steps for name, p in result.phases.items()
                                 if name in ("reset", "place", "preshape", "approach",
                                             "close", "squeeze"))
    lift = (trace.steps >= start) & (trace.steps <= start + result.phases["lift"].steps)
    return trace.palm[lift, 2, 3], 2 * world.settings.timestep, result


def test_the_lift_accelerates_the_palm_gently_and_a_faster_setting_sooner():
    gentle_z, dt, gentle = _lift_palm_z({"lift_accel": 1.0})
    brisk_z, _, brisk = _lift_palm_z({"lift_accel": 20.0})
    assert gentle.phases["lift"].steps > brisk.phases["lift"].steps + 40
    assert gentle_z[-1] - gentle_z[0] == pytest.approx(0.1, abs=0.01)
    speed = np.diff(gentle_z) / dt
    # the palm follows its target: the first 0.1 s of the lift is slower than 0.4 m/s
    early = speed[: int(0.1 / dt)]
    # 10 cm at 1 m/s^2 is too short to cruise: a triangle peaking at sqrt(a d) = 0.32 m/s
    assert early.max() < 0.2 and speed.max() == pytest.approx(0.316, abs=0.05)
    assert np.diff(brisk_z[: int(0.1 / dt)]).max() / dt > 0.3
