"""``graspsim glove stretch-synth`` and ``graspsim glove personalise`` (stretch glove, seed 001)."""

from __future__ import annotations

import argparse
import json

from graspsim.cli._numbers import nonnegative_int, positive_float, positive_int
from graspsim.cli._outputs import add_force_arg, claims_outputs


def register_glove_commands(sub) -> None:
    """Add the stretch-glove subcommands to the ``glove`` group."""
    s = sub.add_parser("stretch-synth", help="write synthetic stretch-glove subjects",
                       description="Synthetic stretch-glove subjects with ground truth: per "
                       "subject a session (don/doff, eight refinement poses, free motion), a "
                       "test session, true joint angles (.npz) and truth YAML.")
    s.add_argument("-o", "--output", required=True, help="folder to write the subjects into")
    add_force_arg(s, "files in a folder that is not empty")
    s.add_argument("--subjects", type=positive_int, default=13, help="subjects (default 13)")
    s.add_argument("--seed", type=nonnegative_int, default=1, help="seed (default 1)")
    s.add_argument("--free-seconds", type=positive_float, default=65.0,
                   help="seconds of free motion per session (default 65)")
    s.add_argument("--json", action="store_true", help="print JSON only")
    s.set_defaults(func=_stretch_synth)

    p = sub.add_parser("personalise", help="bone lengths and thumb offsets from a session",
                       description="Estimate the wearer's bones (GP from the don/doff signal, "
                       "refined over the eight poses) from a stretch-glove session and write "
                       "the subject file that `graspsim hands build human --bones` reads, with "
                       "the wearer's gain per trace and glove-off counts, which `graspsim run "
                       "--glove stretch --subject` uses (the personal observation). The "
                       "estimator is calibrated on synthetic subjects (--population, --seed), "
                       "and the file names that population: the gain is relative to it.")
    p.add_argument("session", help="stretch-glove session recording (raw stretch9, labelled)")
    p.add_argument("-o", "--output", required=True, help="subject YAML to write")
    add_force_arg(p, "an existing subject file")
    p.add_argument("--population", type=positive_int, default=13, help="calibration subjects")
    p.add_argument("--seed", type=nonnegative_int, default=1,
                   help="seed of the calibration population")
    p.add_argument("--json", action="store_true", help="print JSON only")
    p.set_defaults(func=_personalise)


@claims_outputs("output", folder=True)
def _stretch_synth(args: argparse.Namespace) -> int:
    from graspsim.glove.stretch_synthetic import write_stretch_set

    info = write_stretch_set(args.output, args.subjects, args.seed, args.free_seconds)
    print(json.dumps(info) if args.json else
          f"wrote {info['files']} files for {info['subjects']} subjects to {args.output}")
    return 0


@claims_outputs("output")
def _personalise(args: argparse.Namespace) -> int:
    import warnings
    from pathlib import Path

    import numpy as np
    import yaml

    from graspsim.estimate.personal import StretchEstimator, subject_yaml, synthetic_population
    from graspsim.glove.recording_io import read_recording

    rec = read_recording(args.session)
    warnings.filterwarnings("ignore", module="sklearn")
    _, pop = synthetic_population(args.population, np.random.default_rng(args.seed))
    est = StretchEstimator("personal").fit(pop)  # bones as with counts, plus the wearer's gain
    result = est.personalise(rec)
    data = subject_yaml(result, str(args.session),
                        {"population": args.population, "seed": args.seed})
    Path(args.output).write_text(yaml.safe_dump(data, sort_keys=False))
    info = {"output": args.output, "group": data["group"],
            "refinement_samples": result["refinement_samples"],
            "bones_mm": {k: round(v * 1e3, 2) for k, v in data["bones_m"].items()},
            "observation": data["observation"], "gain": data["gain"]}
    print(json.dumps(info) if args.json else
          f"wrote {args.output}: {data['group']} hand, personal observation (gain "
          + " ".join(f"{g:.3f}" for g in data["gain"].values()) + "), "
          + ", ".join(f"{k} {v:.1f} mm" for k, v in info["bones_mm"].items()))
    return 0
