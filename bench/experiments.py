"""Experiment framework throughput: pool vs a plain loop, 2 workers vs 1, Ray vs the pool.

All figures are ratios measured in this one run on the same trials (the machine is shared:
absolute trials/s move with its load, ratios much less):

- ``overhead_ratio``: trials/s of ``experiment run --jobs 1`` (process pool of one, results
  store, chunking, seeds) / trials/s of a plain loop of trial requests in this process over the
  same keys and seeds, worlds reused the same way. Goal >= 0.95. Each side runs ``--reps``
  times, alternated, and the fastest run of each counts. Because a shared machine's load
  swings by tens of percent between consecutive runs, ``framework_share`` is also given: the
  part of the ``--jobs 1`` run's wall time spent outside the trials themselves (1 - the sum
  of the rows' in-worker ``wall_time_s`` / the run's wall time), which load barely moves.
- ``scaling_2_vs_1``: trials/s at ``--jobs 2`` / at ``--jobs 1``; ``ideal_2`` = per-core
  (``--jobs 1``) throughput x 2 cores and ``efficiency`` = measured / ideal.
- ``ray_vs_pool``: trials/s of ``--backend ray --jobs 2`` / the pool's at ``--jobs 2``, with
  Ray already started (its start-up, ~4 s here, is reported apart as ``ray_start_s``) and
  including it (``ray_vs_pool_with_start``). Goal >= 0.90 (overhead <= 10 %).
- ``hands``: the shipped ``experiments/hands.yaml`` end to end at ``--jobs 2``.

Usage: python bench/experiments.py [--seeds N] [--skip-hands] [--skip-ray]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import expand, load_experiment, parse_experiment

ROOT = Path(__file__).resolve().parents[1]


def bench_spec(seeds: int):
    """Two hands x two (object, type) pairs x ``seeds``: trials that run the whole protocol."""
    data = {"name": "bench", "hands": ["bh3", "sah"], "objects": ["can_66", "box_70"],
            "grasp_types": ["power"], "seeds": seeds}
    return parse_experiment(data, ROOT / "bench" / "experiments.yaml")


def plain_loop(spec) -> tuple[float, int]:
    """Seconds for a plain in-process loop of trial requests over the spec's keys (worlds
    reused)."""
    from graspsim.experiments.executors import key_request
    from graspsim.sim.request import TrialRunner

    keys = expand(spec)
    start = time.perf_counter()
    with TrialRunner() as runner:
        for key in keys:
            runner.run(key_request(spec.hands[key.hand], spec.objects[key.object], key,
                                   spec.trial, spec.plan))
    return time.perf_counter() - start, len(keys)


def pool_run(spec, tmp: Path, tag: str, jobs: int, backend: str = "local") -> tuple[float, int,
                                                                                   float]:
    """Seconds for ``experiment run`` of the spec into a fresh folder, trials, in-trial seconds."""
    from graspsim.experiments.store import read_results

    start = time.perf_counter()
    summary = run_experiment(spec, tmp / tag, jobs=jobs, backend=backend, quiet=True,
                             handle_signals=False)
    seconds = time.perf_counter() - start
    assert summary.ran == summary.total and summary.failed == 0, summary.text()
    return seconds, summary.ran, float(read_results(tmp / tag)["wall_time_s"].sum())


def main() -> None:
    """Run the benchmark and print figures plus a final JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds per combination (x4)")
    parser.add_argument("--skip-hands", action="store_true", help="skip experiments/hands.yaml")
    parser.add_argument("--reps", type=int, default=3, help="alternated loop/pool repeats")
    parser.add_argument("--skip-ray", action="store_true", help="skip the Ray figures")
    args = parser.parse_args()
    spec = bench_spec(args.seeds)
    out: dict = {"trials": len(expand(spec)), "cpus": os.cpu_count()}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        loops, pools, shares = [], [], []
        for rep in range(args.reps):  # alternated, so a load change hits both sides
            loops.append(plain_loop(spec)[0])
            seconds, _, inside = pool_run(spec, tmp, f"j1-{rep}", 1)
            pools.append(seconds)
            shares.append(1.0 - inside / seconds)
        n = out["trials"]
        loop_rate, pool1_rate = n / min(loops), n / min(pools)
        out["loop_trials_per_s"] = round(loop_rate, 3)
        out["pool1_trials_per_s"] = round(pool1_rate, 3)
        out["overhead_ratio"] = round(pool1_rate / loop_rate, 3)
        out["framework_share"] = round(min(shares), 4)
        out["runs_s"] = {"loop": [round(v, 2) for v in loops],
                         "pool1": [round(v, 2) for v in pools]}
        print(f"plain loop {loop_rate:.2f} trials/s, pool --jobs 1 {pool1_rate:.2f} trials/s: "
              f"ratio {out['overhead_ratio']} (goal >= 0.95) over {n} trials, best of "
              f"{args.reps} alternated runs (loop {out['runs_s']['loop']} s, pool "
              f"{out['runs_s']['pool1']} s); time outside the trials in the --jobs 1 run: "
              f"{100 * min(shares):.1f} % (best), {100 * max(shares):.1f} % (worst)")

        pool2_rate = n / pool_run(spec, tmp, "j2", 2)[0]
        out["pool2_trials_per_s"] = round(pool2_rate, 3)
        out["scaling_2_vs_1"] = round(pool2_rate / pool1_rate, 3)
        out["ideal_2_trials_per_s"] = round(2 * pool1_rate, 3)
        out["efficiency"] = round(pool2_rate / (2 * pool1_rate), 3)
        print(f"pool --jobs 2 {pool2_rate:.2f} trials/s: x{out['scaling_2_vs_1']} of --jobs 1; "
              f"ideal (per-core x 2) {2 * pool1_rate:.2f}, efficiency {out['efficiency']}")

        if not args.skip_ray:
            try:
                os.environ.setdefault("RAY_AUTH_MODE", "disabled")
                import ray
            except ImportError:
                print("ray not installed: Ray figures skipped (pip install 'graspsim[ray]')")
            else:
                t0 = time.perf_counter()
                ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
                start_s = time.perf_counter() - t0
                try:
                    ray_s = pool_run(spec, tmp, "ray", 2, backend="ray")[0]
                finally:
                    ray.shutdown()
                out["ray_start_s"] = round(start_s, 2)
                out["ray_trials_per_s"] = round(n / ray_s, 3)
                out["ray_vs_pool"] = round((n / ray_s) / pool2_rate, 3)
                out["ray_vs_pool_with_start"] = round((n / (ray_s + start_s)) / pool2_rate, 3)
                print(f"ray --jobs 2 {n / ray_s:.2f} trials/s (start-up {start_s:.1f} s apart): "
                      f"ratio to the pool {out['ray_vs_pool']} (goal >= 0.90); with start-up "
                      f"{out['ray_vs_pool_with_start']}")

        if not args.skip_hands:
            hands = load_experiment(ROOT / "experiments" / "hands.yaml")
            seconds, ran, _ = pool_run(hands, tmp, "hands", 2)
            out["hands"] = {"trials": ran, "seconds": round(seconds, 1),
                            "trials_per_s": round(ran / seconds, 3)}
            print(f"experiments/hands.yaml --jobs 2: {ran} trials in {seconds:.1f} s, "
                  f"{ran / seconds:.2f} trials/s")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
