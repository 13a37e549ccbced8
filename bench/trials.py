"""Full-protocol grasp trials per second for the SAH and the BH3 on a cylinder.

In the same run, a bare ``stepSimulation`` loop over the same scene (the hand holding the
object, same engine settings) takes the same number of steps; ``bare_ratio`` = trial
steps/s / bare steps/s tells how much the protocol adds to the physics itself.
Usage: python bench/trials.py [--trials N] [--object can_66] [--grasp cylindrical]
"""

from __future__ import annotations

import argparse
import json
import time

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim import control
from graspsim.sim.bullet import pybullet
from graspsim.sim.trial import TrialRunner


def bench_hand(name: str, obj_name: str, grasp: str, trials: int) -> dict:
    """Time ``trials`` trials and a bare loop of the same step count for one hand."""
    hand, obj = load_hand(name), load_object(obj_name)
    with TrialRunner() as runner:
        world = runner.world(hand, obj)
        runner.run(hand, obj, grasp, seed=-1 % 2**31)  # warm-up: plan, caches
        steps0, successes = world.steps, 0
        t0 = time.perf_counter()
        for seed in range(trials):
            successes += runner.run(hand, obj, grasp, seed=seed).success
        trial_time = time.perf_counter() - t0
        steps = world.steps - steps0

        # the same scene, hand closed on the object, stepped bare
        world.reset()
        plan = world.plans[grasp]
        world.teleport_hand(plan.palm_position, plan.palm_orientation)
        world.set_joint_positions(plan.preshape)
        control.close_until_stall(world, plan.closed, max_steps=120)
        step, cid = pybullet.stepSimulation, world.client
        t0 = time.perf_counter()
        for _ in range(steps):
            step(physicsClientId=cid)
        bare_time = time.perf_counter() - t0
    steps_per_s = steps / trial_time
    bare = steps / bare_time
    return {"hand": name, "object": obj_name, "grasp": grasp, "trials": trials,
            "successes": successes, "steps_per_trial": steps / trials,
            "trials_per_s": round(trials / trial_time, 2), "steps_per_s": round(steps_per_s),
            "bare_steps_per_s": round(bare), "bare_ratio": round(steps_per_s / bare, 3)}


def main() -> None:
    """Run the benchmark and print figures plus a final JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--object", default="can_66")
    parser.add_argument("--grasp", default="cylindrical")
    args = parser.parse_args()
    out = {}
    for name in ("sah", "bh3"):
        r = bench_hand(name, args.object, args.grasp, args.trials)
        print(f"{name}: {r['trials_per_s']} trials/s ({r['successes']}/{r['trials']} held, "
              f"{r['steps_per_trial']:.0f} steps/trial), {r['steps_per_s']} steps/s, "
              f"bare {r['bare_steps_per_s']} steps/s, ratio {r['bare_ratio']}")
        out[name] = r
    print(json.dumps(out))


if __name__ == "__main__":
    main()
