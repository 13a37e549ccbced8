"""PMD space in use (seed 000 §IV): grasps and teleoperation through the SAH's 3-PMD space.

1. Closed postures: every grasp type's closed posture (13 joints) vs its projection into the
   3- and 4-PMD space clipped to the 90 % box, full physics trials on the type's two shipped
   objects, seeds 0..S-1 (table of successes per type).
2. Synergy-actuated hands (``graspsim hands build sah --synergies 3|2``): SAH with 13
   motors vs 3 vs 2 synergy motors, each hand's own rule plan (the SAH's postures projected
   onto the motors), same objects and seeds; with ``--synergy-plan search`` also each hand's
   own searched plan (planned in what its motors reach, as seed 000 §IV.A plans in the 3-PMD
   space; search seed 0, default SearchConfig) tested on held-out trial seeds 100, 101, ...
3. Teleoperation fingertip agreement: mean fingertip distance between the scaled human hand
   and the SAH over the hold frames of shipped grasp recordings, direct mapping vs pmd:3.
4. Teleoperation grasp success: the shipped demo recordings through the session with
   ``--closing mapped`` (the robot closes to the glove's mapped posture), direct vs pmd:3.

Slow (physics): minutes. ``--seeds`` and ``--files`` trade time for coverage.
Ends with one JSON line.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from graspsim.assets import data_dir
from graspsim.glove.postures import OBJECTS_BY_TYPE
from graspsim.hands import load_hand
from graspsim.mapping.agreement import FingertipComparer
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.analysis import closed_posture_errors
from graspsim.pmd.basis import load_basis
from graspsim.pmd.fit import load_samples
from graspsim.pmd.report import default_heldout
from graspsim.pmd.teleop import mapping_for
from graspsim.types import GRASP_TYPES


def closed_posture_trials(seeds: int) -> dict:
    from graspsim.scene import load_object
    from graspsim.sim.planner import plan_grasp
    from graspsim.sim.request import trial_in
    from graspsim.sim.world import World

    hand = load_hand("sah")
    mapping = compile_mapping(hand)
    basis = load_basis(data_dir("models") / "sah" / "pmd")
    variants = {"13 joints": None, "3-PMD": 3, "4-PMD": 4}
    postures = {k: closed_posture_errors(basis, mapping, m, box=True) for k, m in
                variants.items() if m}
    table: dict[str, dict[str, int]] = {}
    for gtype in GRASP_TYPES:
        table[gtype] = {k: 0 for k in variants}
        for obj in OBJECTS_BY_TYPE[gtype]:
            world = World()
            world.add_hand(hand)
            world.add_object(load_object(obj))
            try:
                for variant, m in variants.items():
                    closed = None
                    if m:
                        h = postures[variant][gtype][1]
                        closed = dict(zip(basis.joint_names, h.tolist(), strict=True))
                    for seed in range(seeds):
                        world.reset()
                        plan = plan_grasp(world, gtype, closed=closed)
                        res = trial_in(world, gtype, plan, seed=seed)
                        table[gtype][variant] += int(bool(res.success))
            finally:
                world.close()
    return {"trials_per_cell": 2 * seeds, "success": table}


def synergy_hands(seeds: int, hands=("sah", "sah_pmd3", "sah_pmd2")) -> dict:
    """Full trials with each hand's own plan: 13 motors vs 3 vs 2 synergy motors."""
    from graspsim.scene import load_object
    from graspsim.sim.request import trial_in
    from graspsim.sim.world import World

    table: dict[str, dict[str, int]] = {g: {} for g in GRASP_TYPES}
    for name in hands:
        hand = load_hand(name)
        name = hand.name
        for gtype in GRASP_TYPES:
            table[gtype][name] = 0
            for obj in OBJECTS_BY_TYPE[gtype]:
                world = World()
                world.add_hand(hand)
                world.add_object(load_object(obj))
                try:
                    for seed in range(seeds):
                        world.reset()
                        res = trial_in(world, gtype, "rule", seed=seed)
                        table[gtype][name] += int(bool(res.success))
                finally:
                    world.close()
    return {"trials_per_cell": 2 * seeds, "success": table}


def heldout_objects(count: int, rng: np.random.Generator, folder) -> dict[str, list[str]]:
    """``count`` held-out primitives per type written under ``folder`` (object.yaml each):
    power: spheres 60-95 mm, cubes 55-80 mm, cylinders; cylindrical: cylinders 50-75 mm
    across, 100-200 mm long; mass 0.1-0.35 kg, friction 0.7-0.9. None is a shipped size."""
    from pathlib import Path

    import yaml

    def cylinder() -> dict:
        return {"type": "cylinder", "radius": round(float(rng.uniform(0.025, 0.0375)), 4),
                "length": round(float(rng.uniform(0.10, 0.20)), 3)}

    makers = {"power": (lambda: {"type": "sphere",
                                 "radius": round(float(rng.uniform(0.03, 0.0475)), 4)},
                        lambda: {"type": "box",
                                 "size": [round(float(rng.uniform(0.055, 0.08)), 4)] * 3},
                        cylinder),
              "cylindrical": (cylinder,)}
    out: dict[str, list[str]] = {}
    for gtype, kinds in makers.items():
        out[gtype] = []
        for i in range(count):
            name = f"heldout_{gtype}_{i:02d}"
            spec = {"description": "held-out primitive (bench/pmd_grasps.py)",
                    "shape": kinds[i % len(kinds)](),
                    "mass": round(float(rng.uniform(0.1, 0.35)), 3),
                    "friction": {"lateral": round(float(rng.uniform(0.7, 0.9)), 2),
                                 "spinning": 0.002, "rolling": 0.0001},
                    "grasp_types": [gtype]}
            path = Path(folder) / name
            path.mkdir(parents=True, exist_ok=True)
            (path / "object.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
            out[gtype].append(str(path))
    return out


def synergy_searched(seeds: int, hands=("sah", "sah_pmd3", "sah_pmd2"),
                     types=GRASP_TYPES, search_seed: int = 0,
                     objects: dict[str, list[str]] | None = None) -> dict:
    """Each hand's own searched plan per (type, object), then ``seeds`` held-out trials
    (``objects``: per type, the objects to use instead of the shipped two)."""
    from graspsim.scene import load_object
    from graspsim.sim.library import plan_case
    from graspsim.sim.request import trial_in
    from graspsim.sim.search import SearchConfig
    from graspsim.sim.world import World

    held = list(range(100, 100 + seeds))
    table: dict[str, dict[str, int]] = {g: {} for g in types}
    for name in hands:
        hand = load_hand(name)
        for gtype in types:
            table[gtype][hand.name] = 0
            for obj_name in (objects or OBJECTS_BY_TYPE)[gtype]:
                obj = load_object(obj_name)
                rec, _ = plan_case(hand, obj, gtype, SearchConfig(), seed=search_seed)
                plan = rec.to_plan(obj.rest_pose)
                with World() as world:
                    world.add_hand(hand)
                    world.add_object(obj)
                    ok = sum(bool(trial_in(world, gtype, plan, seed=s).success) for s in held)
                table[gtype][hand.name] += ok
                print(f"  searched {hand.name:9} {gtype:14} {obj.name:11} {ok}/{len(held)} "
                      f"(source {rec.search.get('source')})", flush=True)
    per_type = {g: len((objects or OBJECTS_BY_TYPE)[g]) for g in types}
    return {"trials_per_cell": {g: k * seeds for g, k in per_type.items()},
            "held_out_seeds": held, "search_seed": search_seed, "success": table}


def fingertip_agreement(files: int) -> dict:
    hand, human = load_hand("sah"), load_hand("human")
    direct, pmd3 = compile_mapping(hand), mapping_for(hand, "pmd:3")
    from graspsim.glove.recording_io import read_recording

    paths = default_heldout()
    paths = paths[:: max(1, len(paths) // files)][:files]
    samples = load_samples(paths, direct.source_names)
    hold = np.concatenate([[p == "hold" for p in read_recording(f).phases] for f in paths])
    angles = samples.human[hold]
    comparer = FingertipComparer(direct, human)
    d_direct = comparer.distances(angles)
    d_pmd = comparer.distances(angles, pmd3)
    return {"frames": int(len(angles)), "files": len(paths),
            "direct_mm": round(1000 * float(d_direct.mean()), 2),
            "pmd3_mm": round(1000 * float(d_pmd.mean()), 2),
            "per_finger_direct_mm": {r: round(1000 * float(d_direct[:, i].mean()), 1)
                                     for i, (r, _) in enumerate(comparer.pairs)},
            "per_finger_pmd3_mm": {r: round(1000 * float(d_pmd[:, i].mean()), 1)
                                   for i, (r, _) in enumerate(comparer.pairs)}}


def teleoperation_success() -> dict:
    from graspsim.pipeline import SessionConfig
    from graspsim.pipeline.runner import run_sources
    from graspsim.pipeline.sources import replay_source

    files = sorted((data_dir("recordings") / "demo").glob("*/*_[0-9][0-9].csv"))
    out = {}
    for kind in ("direct", "pmd:3"):
        sources = [replay_source(f) for f in files]
        cfg = SessionConfig(hands=("sah",), closing="mapped", mapping=kind)
        report = run_sources(sources, cfg, "default", progress=False)
        per_type: dict[str, list[int]] = {}
        for e in report.events:
            ok = e.success("sah")
            if ok is not None and e.true_label:
                per_type.setdefault(e.true_label, []).append(int(ok))
        out[kind] = {t: f"{sum(v)}/{len(v)}" for t, v in sorted(per_type.items())}
        out[kind]["all"] = f"{sum(sum(v) for v in per_type.values())}/" \
                           f"{sum(len(v) for v in per_type.values())}"
    return {"recordings": len(files), "success": out}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--files", type=int, default=80)
    ap.add_argument("--skip-teleop", action="store_true")
    ap.add_argument("--skip-closed", action="store_true")
    ap.add_argument("--synergy-hands", default="sah,sah_pmd3,sah_pmd2",
                    help="hands (names or folders) for the synergy experiment")
    ap.add_argument("--synergy-plan", choices=("rule", "search"), default="rule",
                    help="search: also each synergy hand's own searched plan (held-out seeds)")
    ap.add_argument("--types", default=",".join(GRASP_TYPES),
                    help="grasp types of the searched-plan part (comma-separated)")
    ap.add_argument("--skip-fingertips", action="store_true")
    ap.add_argument("--skip-synergy-rule", action="store_true")
    ap.add_argument("--heldout", type=int, default=0, metavar="N",
                    help="searched-plan part on N generated held-out primitives per type "
                         "(power, cylindrical) instead of the shipped objects")
    ap.add_argument("--heldout-seed", type=int, default=20261222)
    args = ap.parse_args()
    t0 = time.perf_counter()
    n = 2 * args.seeds
    trials = None
    if not args.skip_closed:
        trials = closed_posture_trials(args.seeds)
        print(f"SAH closed postures vs their PMD projections (90 % box), successes of {n} "
              "trials (2 objects x seeds):")
        cols = list(next(iter(trials["success"].values())))
        print(f"  {'grasp type':<14}" + "".join(f"{c:>11}" for c in cols))
        for gtype, row in trials["success"].items():
            print(f"  {gtype:<14}" + "".join(f"{row[c]:>8}/{n:<2}" for c in cols))
    result: dict = {"closed_postures": trials}
    if not args.skip_synergy_rule:
        syn = synergy_hands(args.seeds, tuple(args.synergy_hands.split(",")))
        print(f"synergy-actuated SAH variants, each with its own plan: successes of {n} trials")
        cols = list(next(iter(syn["success"].values())))
        print(f"  {'grasp type':<14}" + "".join(f"{c:>11}" for c in cols))
        for gtype, row in syn["success"].items():
            print(f"  {gtype:<14}" + "".join(f"{row[c]:>8}/{n:<2}" for c in cols))
        result["synergy_hands"] = syn
    if args.synergy_plan == "search":
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            objects = (heldout_objects(args.heldout, np.random.default_rng(args.heldout_seed),
                                       tmp) if args.heldout else None)
            found = synergy_searched(args.seeds, tuple(args.synergy_hands.split(",")),
                                     tuple(args.types.split(",")), objects=objects)
        print("synergy-actuated SAH variants, each with its own searched plan: successes of "
              f"held-out trials ({'generated' if objects else 'shipped'} objects)")
        for gtype, row in found["success"].items():
            k = found["trials_per_cell"][gtype]
            print(f"  {gtype:<14}" + "".join(f"{row[c]:>8}/{k:<3}" for c in row))
        result["synergy_searched"] = found
        if objects:
            result["heldout_objects"] = {"count": args.heldout, "seed": args.heldout_seed}
    if not args.skip_fingertips:
        agree = fingertip_agreement(args.files)
        print(f"fingertip distance, hold frames of {agree['files']} shipped recordings "
              f"({agree['frames']} frames): direct {agree['direct_mm']} mm, pmd:3 "
              f"{agree['pmd3_mm']} mm")
        result["fingertips"] = agree
    if not args.skip_teleop:
        tele = teleoperation_success()
        for kind, row in tele["success"].items():
            print(f"teleoperation, {tele['recordings']} demo recordings, --closing mapped, "
                  f"--mapping {kind}: {row}")
        result["teleoperation"] = tele
    result["seconds"] = round(time.perf_counter() - t0, 1)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
