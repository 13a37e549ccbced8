"""``graspsim map`` and ``graspsim map tune``: a recording mapped onto a robot hand."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from graspsim.cli._inputs import add_range_arg
from graspsim.cli._outputs import add_force_arg, claims_outputs
from graspsim.model.text import json_text

#: ``graspsim map tune …`` is parsed as this hidden command (see graspsim.cli.main), since an
#: argparse sub-command would swallow the recording path of plain ``graspsim map``.
MAP_TUNE = "map-tune"


def register(subparsers) -> None:
    """Add ``map`` (and the hidden ``map-tune``) to the graspsim command."""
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
    add_force_arg(p, "an existing --trajectory file")
    p.set_defaults(func=_map)
    t = subparsers.add_parser(
        MAP_TUNE, prog="graspsim map tune",
        description="Least-squares fit of the weights and offsets a mapping already uses, "
                    "so the robot's fingertips follow the (scaled) human fingertips.")
    _mapping_args(t)
    t.add_argument("-o", "--output", metavar="YAML",
                   help="write the tuned mapping section here (default: print it)")
    add_force_arg(t, "an existing output file")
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
    add_range_arg(p)


def _mapping_inputs(args: argparse.Namespace):
    """(compiled robot mapping, human hand, human postures, their times) of map/map tune."""
    from graspsim.hands import load_hand
    from graspsim.mapping.joints import compile_mapping

    mapping = compile_mapping(load_hand(args.hand))
    angles, times = _human_angles(args.recording, args.column_map, args.calibration,
                                  args.allow_out_of_range)
    return mapping, load_hand(args.human), angles, times


def _human_angles(paths, column_map, calibration_path, allow_out_of_range=False):
    """Concatenated (N, 22) human postures of recordings, with their times."""
    from graspsim.estimate import HumanPoseCompleter
    from graspsim.glove.angles import to_radians
    from graspsim.glove.loading import load_recording_with_calibration

    postures, times = [], []
    for path in paths:
        rec, cal = load_recording_with_calibration(path, column_map, calibration_path,
                                                   allow_out_of_range)
        angles = to_radians(rec.values, rec.units, rec.channels, cal, source=rec.source)
        postures.append(HumanPoseCompleter(rec.channels).complete(angles))
        times.append(rec.times)
    return np.concatenate(postures), np.concatenate(times)


@claims_outputs("trajectory")
def _map(args: argparse.Namespace) -> int:
    from graspsim.mapping.agreement import fingertip_agreement

    mapping, human, angles, times = _mapping_inputs(args)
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
    if args.trajectory:
        out["wrote"] = [str(args.trajectory)]
    if args.json:
        print(json_text(out))
        return 0
    print(f"{out['hand']}: {out['frames']} frames mapped from {len(args.recording)} recording(s)")
    print(f"{'joint':<24}{'min deg':>9}{'max deg':>9}")
    for name, lo, hi in zip(out["joints"], out["min"], out["max"], strict=True):
        print(f"{name:<24}{np.degrees(lo):9.1f}{np.degrees(hi):9.1f}")
    print(f"mean fingertip distance: {agreement.mean_distance * 1000:.1f} mm "
          f"(human hand scaled x{agreement.scale:.2f})")
    for finger, d in agreement.per_finger.items():
        print(f"  {finger:<10}{d * 1000:7.1f} mm")
    if args.trajectory:
        print(f"wrote {args.trajectory}")
    return 0


@claims_outputs("output")
def _map_tune(args: argparse.Namespace) -> int:
    import yaml

    from graspsim.mapping.agreement import tune_mapping

    mapping, human, angles, _ = _mapping_inputs(args)
    tuned, before, after = tune_mapping(mapping, human, angles)
    section = {"mapping": tuned.to_dict()}
    text = yaml.safe_dump(section, sort_keys=False)
    if args.output:
        Path(args.output).write_text(text)
    if args.json:
        print(json_text({"before_m": before.mean_distance, "after_m": after.mean_distance,
                          "mapping": section["mapping"],
                          **({"wrote": [str(args.output)]} if args.output else {})}))
        return 0
    print(f"mean fingertip distance: {before.mean_distance * 1000:.1f} mm -> "
          f"{after.mean_distance * 1000:.1f} mm")
    if args.output:
        print(f"wrote {args.output} (the tuned mapping: paste it into hand.yaml)")
    else:
        print(text, end="")
    return 0
