"""Sub-commands of the glove-to-grasp pipeline: ``map``, ``run``, ``demo``, ``view``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError, RecordingError, UnknownNameError


def register(subparsers) -> None:
    """Add ``map``, ``run``, ``demo`` and ``view`` to the graspsim command."""
    _register_map(subparsers)
    _register_run(subparsers)
    _register_demo(subparsers)
    p = subparsers.add_parser(
        "view", help="open the rerun viewer on a recording (.rrd)",
        description="Open the rerun viewer on a .rrd file written by --rrd or the demo.")
    p.add_argument("path", help="the .rrd file")
    p.set_defaults(func=_view)


# ---------------------------------------------------------------------------------- map
#: ``graspsim map tune …`` is parsed as this hidden command (see graspsim.cli.main), since an
#: argparse sub-command would swallow the recording path of plain ``graspsim map``.
MAP_TUNE = "map-tune"


def _register_map(subparsers) -> None:
    p = subparsers.add_parser(
        "map", help="map a glove recording onto a robot hand (and 'map tune' to fit it)",
        description=(
            "Direct joint mapping (the hand.yaml 'mapping' section): each robot joint is "
            "gain * (weighted human joint angles) + offset, clipped to its limits. Prints the "
            "robot joint trajectory's range and the mean fingertip distance between the "
            "size-scaled human hand and the robot hand. 'graspsim map tune --hand H REC... "
            "[-o YAML]' fits the mapping's gains and offsets by least squares on that "
            "distance."))
    _mapping_args(p)
    p.add_argument("--json", action="store_true", help="print JSON only")
    p.add_argument("--trajectory", metavar="CSV", help="write the robot joint trajectory here")
    p.set_defaults(func=_map)
    t = subparsers.add_parser(
        MAP_TUNE, prog="graspsim map tune",
        description="Least-squares fit of the weights and offsets a mapping already uses, "
                    "so the robot's fingertips follow the (scaled) human fingertips.")
    _mapping_args(t)
    t.add_argument("-o", "--output", metavar="YAML",
                   help="write the tuned mapping section here (default: print it)")
    t.add_argument("--json", action="store_true", help="print JSON only")
    t.set_defaults(func=_map_tune)


def _mapping_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hand", required=True, help="robot hand name or path (see 'hands list')")
    p.add_argument("recording", nargs="+", metavar="RECORDING",
                   help="glove recording(s) (graspsim CSV, .npz, or text with --column-map)")
    p.add_argument("--column-map", metavar="YAML", help="column map for third-party text files")
    p.add_argument("--calibration", metavar="YAML",
                   help="calibration (default: calibration.yaml beside the recording)")
    p.add_argument("--human", default="human", help="human hand model (default: human)")


def _human_angles(paths, column_map, calibration_path):
    """Concatenated (N, 22) human postures of recordings, with their times."""
    from graspsim.estimate import HumanPoseCompleter

    postures, times = [], []
    for path in paths:
        rec, cal = load_recording_with_calibration(path, column_map, calibration_path)
        angles = cal.apply(rec.values, rec.channels) if cal is not None else _as_rad(rec)
        postures.append(HumanPoseCompleter(rec.channels).complete(angles))
        times.append(rec.times)
    return np.concatenate(postures), np.concatenate(times)


def _as_rad(rec) -> np.ndarray:
    if rec.units == "rad":
        return np.asarray(rec.values, float)
    if rec.units == "deg":
        return np.deg2rad(rec.values)
    raise RecordingError(f"{rec.source}: raw values and no calibration (give --calibration)")


def load_recording_with_calibration(path, column_map=None, calibration_path=None):
    """Read a recording and its calibration (given, or calibration.yaml beside it)."""
    from graspsim.glove import read_recording
    from graspsim.glove.calibration import Calibration

    p = Path(path)
    if not p.exists():
        raise RecordingError(f"{p}: no such recording")
    rec = read_recording(p, column_map=column_map)
    cal_path = Path(calibration_path) if calibration_path else p.parent / "calibration.yaml"
    cal = None
    if rec.units == "raw":
        if not cal_path.exists():
            raise RecordingError(f"{p}: raw values and no calibration ({cal_path} not found)")
        cal = Calibration.load(cal_path)
    return rec, cal


def _map(args: argparse.Namespace) -> int:
    from graspsim.hands import load_hand
    from graspsim.hands.agreement import fingertip_agreement
    from graspsim.hands.mapping import compile_mapping

    mapping = compile_mapping(load_hand(args.hand))
    human = load_hand(args.human)
    angles, times = _human_angles(args.recording, args.column_map, args.calibration)
    robot = mapping.full(angles)
    agreement = fingertip_agreement(mapping, human, angles)
    if args.trajectory:
        header = "time," + ",".join(mapping.hand.joint_names)
        np.savetxt(args.trajectory, np.column_stack([times, robot]), delimiter=",",
                   header=header, comments="", fmt="%.6g")
    out = {
        "hand": mapping.hand.name,
        "frames": int(len(angles)),
        "joints": list(mapping.hand.joint_names),
        "min": robot.min(axis=0).round(5).tolist(),
        "max": robot.max(axis=0).round(5).tolist(),
        "mean_fingertip_distance_m": round(agreement.mean_distance, 5),
        "per_finger_m": {k: round(v, 5) for k, v in agreement.per_finger.items()},
        "human_scale": round(agreement.scale, 4),
        "times": np.round(times, 5).tolist(),
        "trajectory": np.round(robot, 5).tolist(),  # frames x joints, radians
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{out['hand']}: {out['frames']} frames mapped from {len(args.recording)} recording(s)")
    print(f"{'joint':<24}{'min deg':>9}{'max deg':>9}")
    for name, lo, hi in zip(out["joints"], out["min"], out["max"], strict=True):
        print(f"{name:<24}{np.degrees(lo):9.1f}{np.degrees(hi):9.1f}")
    print(f"mean fingertip distance: {agreement.mean_distance * 1000:.1f} mm "
          f"(human hand scaled x{agreement.scale:.2f})")
    for finger, d in agreement.per_finger.items():
        print(f"  {finger:<10}{d * 1000:7.1f} mm")
    return 0


def _map_tune(args: argparse.Namespace) -> int:
    import yaml

    from graspsim.hands import load_hand
    from graspsim.hands.agreement import tune_mapping
    from graspsim.hands.mapping import compile_mapping

    mapping = compile_mapping(load_hand(args.hand))
    human = load_hand(args.human)
    angles, _ = _human_angles(args.recording, args.column_map, args.calibration)
    tuned, before, after = tune_mapping(mapping, human, angles)
    section = {"mapping": tuned.to_dict()}
    text = yaml.safe_dump(section, sort_keys=False)
    if args.output:
        Path(args.output).write_text(text)
    if args.json:
        print(json.dumps({"before_m": before.mean_distance, "after_m": after.mean_distance,
                          "mapping": section["mapping"]}))
        return 0
    print(f"mean fingertip distance: {before.mean_distance * 1000:.1f} mm -> "
          f"{after.mean_distance * 1000:.1f} mm")
    if args.output:
        print(f"tuned mapping written to {args.output} (paste it into hand.yaml)")
    else:
        print(text, end="")
    return 0


# ---------------------------------------------------------------------------------- run
def _register_run(subparsers) -> None:
    p = subparsers.add_parser(
        "run", help="drive hands from a glove source and test each recognised grasp",
        description=(
            "The glove-to-grasp pipeline: glove frames -> calibration -> online grasp-type "
            "recognition -> pre-shape -> direct joint mapping -> each hand in its own PyBullet "
            "world -> a physics trial per robot hand at every recognised grasp. Sources: "
            "replay:FILE (as fast as possible), serial:PORT (live, real time), emulate (an "
            "emulated glove on a pseudo-terminal), synthetic (a generated subject)."))
    p.add_argument("--source", required=True,
                   help="replay:FILE | serial:PORT | emulate | synthetic")
    _session_args(p)
    p.add_argument("--column-map", metavar="YAML", help="column map for replay of text files")
    p.add_argument("--calibration", metavar="YAML",
                   help="calibration (default: calibration.yaml beside a replayed file; "
                        "the emulated/synthetic glove's own calibration otherwise)")
    p.add_argument("--seconds", type=float, default=None,
                   help="stop a live source after this long (default: until it ends)")
    p.add_argument("--baud", type=int, default=115200, help="serial baud rate")
    p.add_argument("--results", metavar="CSV", help="append each grasp's results to this CSV")
    p.add_argument("--follow", choices=("kinematic", "physics"), default="kinematic",
                   help="how hands follow the glove between grasps: joints set to the mapped "
                        "posture (default) or driven by their motors with physics steps")
    p.set_defaults(func=_run)


def _session_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hands", default="human,bh3,sah",
                   help="comma-separated hands (default: human,bh3,sah)")
    p.add_argument("--object", help="object for every trial (default: the recording's, else "
                                    "the library object suited to the recognised type)")
    p.add_argument("--classifier", default="default", help="classifier name or folder")
    p.add_argument("--threshold", type=float, default=0.5,
                   help="class probability below which the grasp type is 'unknown'")
    p.add_argument("--closing", choices=("type", "mapped"), default="type",
                   help="closing posture: the grasp type's (default) or the glove's mapped one")
    p.add_argument("--seed", type=int, default=0,
                   help="session seed; each trial's seed derives from it, the recording, the "
                        "grasp's index in it and the hand (default 0)")
    p.add_argument("--rrd", metavar="PATH", help="write a rerun recording here")
    p.add_argument("--video", metavar="MP4",
                   help="render the trials to an mp4 (tiny renderer, mp4v); without --rrd the "
                        "rerun file goes beside it")
    p.add_argument("--json", action="store_true", help="print JSON only")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _session_config(args):
    from graspsim.pipeline import SessionConfig

    hands = tuple(h.strip() for h in args.hands.split(",") if h.strip())
    if not hands:
        raise GraspSimError("--hands: name at least one hand")
    return SessionConfig(hands=hands, object=args.object, threshold=args.threshold,
                         closing=args.closing, seed=args.seed,
                         follow=getattr(args, "follow", "kinematic"))


def _run(args: argparse.Namespace) -> int:
    from graspsim.pipeline_sources import open_source

    config = _session_config(args)
    source = open_source(args.source, column_map=args.column_map,
                         calibration=args.calibration, baud=args.baud, seed=args.seed,
                         seconds=args.seconds)
    from graspsim.demo import run_sources

    report = run_sources([source], config, args.classifier, rrd=args.rrd, video=args.video,
                         progress=not (args.quiet or args.json), results=args.results)
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        print(report.table())
    return 0


# ---------------------------------------------------------------------------------- demo
def _register_demo(subparsers) -> None:
    p = subparsers.add_parser(
        "demo", help="the main job: replay shipped recordings through the whole pipeline",
        description=(
            "Replays the shipped glove recordings through the whole pipeline for the human "
            "hand, the BH3 and the SAH: recognises each grasp, pre-shapes and closes each "
            "robot hand on a matching object, tests the grasp in physics, prints a summary "
            "table and writes DIR/demo.rrd and DIR/results.csv. No hardware, no network."))
    p.add_argument("--out", default="demo-out", help="output folder (default: demo-out)")
    p.add_argument("--per-type", type=int, default=3,
                   help="recordings replayed per grasp type (default: 3)")
    p.add_argument("--hands", default="human,bh3,sah", help="hands (default: human,bh3,sah)")
    p.add_argument("--classifier", default="default", help="classifier name or folder")
    p.add_argument("--recordings", default=None,
                   help="folder of subject folders of recordings (default: recordings/demo, "
                        "subjects the shipped classifiers were not trained on)")
    p.add_argument("--seed", type=int, default=0,
                   help="session seed; each trial's seed derives from it, the recording, the "
                        "grasp's index in it and the hand (default 0)")
    p.add_argument("--no-rrd", action="store_true", help="do not write demo.rrd")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_demo)


def _demo(args: argparse.Namespace) -> int:
    from graspsim.demo import run_demo

    report = run_demo(out=Path(args.out), per_type=args.per_type,
                      hands=tuple(h.strip() for h in args.hands.split(",") if h.strip()),
                      classifier=args.classifier, recordings=args.recordings,
                      rrd=not args.no_rrd, progress=not args.quiet, seed=args.seed)
    print(report.table())
    print(f"wrote {report.results_path}" + (f" and {report.rrd_path}" if report.rrd_path else ""))
    return 0


# ---------------------------------------------------------------------------------- view
def _view(args: argparse.Namespace) -> int:
    import shutil
    import subprocess

    path = Path(args.path)
    if not path.is_file():
        raise UnknownNameError("recording file", str(path), [])
    exe = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    if not Path(exe).exists():
        raise GraspSimError("the rerun viewer is not installed (pip install rerun-sdk)")
    return subprocess.call([exe, str(path)])
