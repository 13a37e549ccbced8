"""Experiment success of hands imported from a URDF alone (`graspsim hands import`).

Imports each named hand with the default import (posture search and approach inference on):
``bh3`` and ``sah`` from their generated URDFs (models/NAME/hand.urdf), ``claw3``, ``quad4``
and ``penta5`` from the fixture generator (tests/handimport/fixture_hands.py, hands of other
makes not tuned on). Then runs one experiment over the imported hands (and, with
``--shipped``, the shipped bh3 / sah beside them) with ``plan: search`` (default
SearchConfig) on the shipped objects: ``--types all`` every object with its suited grasp types
(as experiments/hands_search.yaml), ``--types wrap`` the power and cylindrical objects only.
Prints the success per hand, per (hand, grasp type) and per case, then one JSON line.

Usage: python bench/hands_import.py [--hands sah,penta5] [--types all|wrap] [--seeds 10]
       [--shipped] [--jobs 1] [--out DIR]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ("claw3", "quad4", "penta5")
SHIPPED = ("bh3", "sah")


def _fixture_module():
    spec = importlib.util.spec_from_file_location(
        "fixture_hands", ROOT / "tests" / "handimport" / "fixture_hands.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["fixture_hands"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def source_urdf(name: str, folder: Path) -> Path:
    """The URDF a hand is imported from (a fixture is written under ``folder`` first)."""
    if name in SHIPPED:
        return ROOT / "models" / name / "hand.urdf"
    if name in FIXTURES:
        return _fixture_module().write_fixture(name, folder / "urdfs")
    raise SystemExit(f"unknown hand {name!r} (known: {', '.join(SHIPPED + FIXTURES)})")


def import_one(name: str, folder: Path) -> tuple[Path, float]:
    """``graspsim hands import URDF -o folder/NAME_imported --force``; (folder, seconds)."""
    out = folder / f"{name}_imported"
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "graspsim", "hands", "import", str(source_urdf(name, folder)),
           "-o", str(out), "--force", "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"import of {name} failed: {done.stderr.strip()}")
    return out, time.perf_counter() - t0


def success(results: Path) -> dict:
    """Success per hand, per (hand, type) and per (hand, object, type) over rows that ran."""
    import pandas as pd

    frame = pd.read_parquet(results)
    ran = frame[frame["status"] == "ok"]

    def rates(keys):
        return {"/".join(k) if isinstance(k, tuple) else k:
                {"rate": round(float(g["success"].mean()), 4), "n": int(len(g))}
                for k, g in ran.groupby(keys)}
    return {"hands": rates("hand"), "types": rates(["hand", "grasp_type"]),
            "cases": rates(["hand", "object", "grasp_type"]),
            "not_run": int((frame["status"] != "ok").sum())}


def print_report(got: dict, types: str, seeds: int, run_s: float, seconds: dict) -> None:
    """The figures of one run, then one JSON line."""
    print(f"\nplan: search, {seeds} seeds, objects {types} ({run_s:.0f} s):")
    for key, r in got["hands"].items():
        print(f"  {key:18s} {100 * r['rate']:5.1f} %  ({r['n']} trials)")
    print("per grasp type:")
    for key, r in got["types"].items():
        print(f"  {key:32s} {100 * r['rate']:5.1f} %")
    print("per case:")
    for key, r in got["cases"].items():
        print(f"  {key:40s} {100 * r['rate']:5.1f} %")
    print(json.dumps({"bench": "hands_import", "types": types, "seeds": seeds,
                      "import_s": seconds, "run_s": round(run_s, 1),
                      "hands": {k: v["rate"] for k, v in got["hands"].items()},
                      "grasp_types": {k: v["rate"] for k, v in got["types"].items()}}))


def main(argv: list[str] | None = None) -> int:
    """Import, run, print."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hands", default="bh3,sah,claw3,quad4,penta5")
    p.add_argument("--types", choices=("all", "wrap"), default="all")
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--shipped", action="store_true", help="run the shipped bh3/sah beside")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--out", help="working folder (default: a temporary one)")
    args = p.parse_args(argv)
    folder = Path(args.out or tempfile.mkdtemp(prefix="hands_import_"))
    folder.mkdir(parents=True, exist_ok=True)
    names = [n for n in args.hands.split(",") if n]
    hands, seconds = [], {}
    for name in names:
        out, took = import_one(name, folder)
        hands.append(str(out))
        seconds[name] = round(took, 1)
        print(f"imported {name} in {took:.0f} s -> {out}", flush=True)
    if args.shipped:
        hands += [n for n in names if n in SHIPPED]
    spec = {"name": "hands_import", "hands": hands, "grasp_types": "suited",
            "objects": "all" if args.types == "all" else {"by_type": ["power", "cylindrical"]},
            "seeds": args.seeds, "plan": "search"}
    spec_path = folder / "hands_import.yaml"
    spec_path.write_text(yaml.safe_dump(spec, sort_keys=False))
    results = folder / "results"
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "graspsim", "experiment", "run", str(spec_path), "-o",
           str(results), "--jobs", str(args.jobs), "--quiet", "--json", "--force"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"experiment run failed ({done.returncode}): {done.stderr.strip()}")
    run_s = time.perf_counter() - t0
    print_report(success(results), args.types, args.seeds, run_s, seconds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
