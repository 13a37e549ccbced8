"""Full-protocol grasp trials per second for the SAH and the BH3 on a cylinder.

Like for like, in the same run: each trial is run twice with the same seed in the same world
(a trial is deterministic, so both runs take exactly the same steps through exactly the same
states), the two runs interleaved trial by trial. The first run is timed as is
(``trials_per_s``, ``steps_per_s``); in the second every ``stepSimulation`` call is timed,
which gives the physics alone over those very steps (``bare_steps_per_s``). ``bare_ratio`` =
trial steps/s / bare steps/s: how much the protocol (Python, readouts, quality metric) adds
to the physics. For reference, ``held_loop_steps_per_s`` is a plain loop of the same number
of steps with the hand closed on the object. The machine is shared: compare the ratios.
Usage: python bench/trials.py [--trials N] [--object can_66] [--grasp cylindrical]
       [--hands sah,bh3]
"""

from __future__ import annotations

import argparse
import json
import time

from graspsim.sim import control
from graspsim.sim.bullet import pybullet
from graspsim.sim.request import TrialRequest, TrialRunner


class _TimedStep:
    """Stands in for pybullet.stepSimulation and adds up the time spent inside it."""

    def __init__(self, step):
        self.step, self.seconds, self.calls = step, 0.0, 0

    def __call__(self, *args, **kwargs):
        t0 = time.perf_counter()
        out = self.step(*args, **kwargs)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out


def bench_hand(name: str, obj_name: str, grasp: str, trials: int) -> dict:
    """Time ``trials`` trials, then the physics of the same trials, for one hand."""
    def request(seed: int) -> TrialRequest:
        return TrialRequest(name, obj_name, grasp, seed, plan="library")

    with TrialRunner() as runner:
        world = runner.world(request(0))
        runner.run(request(-1 % 2**31))  # warm-up: plan, caches
        timed = _TimedStep(pybullet.stepSimulation)
        trial_time, steps, results = 0.0, 0, []
        for seed in range(trials):  # the two passes interleaved, so machine load hits both
            steps0, t0 = world.steps, time.perf_counter()
            results.append(runner.run(request(seed)))
            trial_time += time.perf_counter() - t0
            steps += world.steps - steps0
            pybullet.stepSimulation = timed
            try:
                again = runner.run(request(seed))
            finally:
                pybullet.stepSimulation = timed.step
            if again != results[-1]:
                raise RuntimeError("the timed pass did not repeat the trial")
        if timed.calls != steps:
            raise RuntimeError("the timed pass did not repeat the trials step for step")
        successes = sum(r.success for r in results)

        # reference: the hand closed on the object, stepped bare for as many steps
        plan = runner.resolve(request(0)).plan
        world.reset()
        world.teleport_hand(plan.palm_position, plan.palm_orientation)
        world.set_joint_positions(plan.preshape)
        control.close_until_stall(world, plan.closed, max_steps=120)
        step, cid = pybullet.stepSimulation, world.client
        t0 = time.perf_counter()
        for _ in range(steps):
            step(physicsClientId=cid)
        held_loop = steps / (time.perf_counter() - t0)
    steps_per_s = steps / trial_time
    bare = steps / timed.seconds
    phases: dict[str, float] = {}
    for r in results:
        for k, p in r.phases.items():
            phases[k] = phases.get(k, 0) + p.steps / trials
    return {"hand": name, "object": obj_name, "grasp": grasp, "trials": trials,
            "successes": successes, "steps_per_trial": round(steps / trials, 1),
            "steps_per_phase": {k: round(v, 1) for k, v in phases.items()},
            "trials_per_s": round(trials / trial_time, 2), "steps_per_s": round(steps_per_s),
            "bare_steps_per_s": round(bare), "bare_ratio": round(steps_per_s / bare, 3),
            "held_loop_steps_per_s": round(held_loop),
            "solver_iterations": world.settings.solver_iterations,
            "timestep": world.settings.timestep}


def main() -> None:
    """Run the benchmark and print figures plus a final JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--object", default="can_66")
    parser.add_argument("--grasp", default="cylindrical")
    parser.add_argument("--hands", default="sah,bh3")
    args = parser.parse_args()
    out = {}
    for name in args.hands.split(","):
        r = bench_hand(name, args.object, args.grasp, args.trials)
        print(f"{name}: {r['trials_per_s']} trials/s ({r['successes']}/{r['trials']} held, "
              f"{r['steps_per_trial']:.0f} steps/trial), {r['steps_per_s']} steps/s, "
              f"physics alone {r['bare_steps_per_s']} steps/s, ratio {r['bare_ratio']} "
              f"(held-loop reference {r['held_loop_steps_per_s']} steps/s)")
        out[name] = r
    print(json.dumps(out))


if __name__ == "__main__":
    main()
