"""``graspsim trial``: one physics grasp trial from the command line."""

from __future__ import annotations

import argparse

from graspsim.cli._numbers import nonnegative_int, positive_float
from graspsim.model.text import json_text
from graspsim.types import GRASP_TYPES


def register(subparsers) -> None:
    """Add the ``trial`` sub-command."""
    p = subparsers.add_parser(
        "trial", help="run one physics grasp trial (close, lift, hold, six-direction test)",
        description="Pre-shape, approach, close and squeeze a hand on an object, lift it 10 cm, "
                    "hold 0.5 s, then push the object with m*a along +-x, +-y, +-z (gravity off; "
                    "hook grips: lift-and-hold only). Success: the object moves < 2 cm and "
                    "turns < 15 deg relative to the palm in every direction.")
    p.add_argument("--hand", required=True, help="hand name from models/ or a hand.yaml path")
    p.add_argument("--object", required=True, help="object name from objects/ or a path")
    p.add_argument("--grasp", required=True, help=f"grasp type: {', '.join(GRASP_TYPES)}")
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the pose jitter (default 0)")
    p.add_argument("--accel", type=positive_float, default=9.81,
                   help="disturbance acceleration in m/s^2 (default 9.81; 0.5 as DRO-Grasp)")
    p.add_argument("--json", action="store_true", help="print the result as JSON only")
    p.add_argument("--rrd", metavar="PATH",
                   help="write the trial to a rerun recording (open with graspsim view PATH)")
    p.set_defaults(func=_trial)


def _trial(args: argparse.Namespace) -> int:
    from graspsim.errors import UnknownNameError

    if args.grasp not in GRASP_TYPES:
        raise UnknownNameError("grasp type", args.grasp, GRASP_TYPES)
    from graspsim.hands import load_hand
    from graspsim.scene import load_object
    from graspsim.sim.trial import TrialConfig, TrialRunner

    hand, obj = load_hand(args.hand), load_object(args.object)
    with TrialRunner(config=TrialConfig(accel=args.accel)) as runner:
        recorder = None
        if args.rrd:
            from graspsim.sim.trace import TraceRecorder

            recorder = TraceRecorder(runner.world(hand, obj))
        result = runner.run(hand, obj, args.grasp, seed=args.seed,
                            observer=recorder.observer() if recorder else None)
    if recorder is not None:
        from graspsim.log.trial import write_trial_rrd

        write_trial_rrd(args.rrd, hand, recorder.trace(), result, obj)
    if args.json:
        out = result.to_dict()
        if args.rrd:
            out["wrote"] = [str(args.rrd)]
        print(json_text(out))
        return 0
    print(format_result(result))
    if args.rrd:
        print(f"wrote {args.rrd}")
    return 0


def format_result(result) -> str:
    """A short human-readable table of a TrialResult."""
    verdict = "SUCCESS" if result.success else f"FAILED ({result.reason})"
    lines = [f"{result.hand} / {result.object} / {result.grasp_type} (seed {result.seed}): "
             f"{verdict}",
             f"  lift+hold: {result.lift_displacement * 1000:6.1f} mm  "
             f"{result.lift_rotation:5.1f} deg"]
    for name, d in result.directions.items():
        lines.append(f"  {name:>3} @ {result.accel:g} m/s2: {d.displacement * 1000:6.1f} mm  "
                     f"{d.rotation:5.1f} deg  {'held' if d.held else 'LOST'}")
    contacts = ", ".join(f"{k}:{v}" for k, v in sorted(result.contacts_per_link.items()))
    lines.append(f"  contacts: {contacts or 'none'}")
    if result.quality is not None:
        q = result.quality
        lines.append(f"  quality: epsilon {q.epsilon:.4f}  volume {q.volume:.3g}  "
                     f"force closure {'yes' if q.force_closure else 'no'}  ({q.n_contacts} pts)")
    phases = "  ".join(f"{k} {v.steps}" for k, v in result.phases.items())
    lines.append(f"  steps: {phases}  = {result.steps} in {result.seconds * 1000:.0f} ms")
    if result.detail:
        lines.append(f"  detail: {result.detail}")
    return "\n".join(lines)
