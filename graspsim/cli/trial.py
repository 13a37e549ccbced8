"""``graspsim trial``: one physics grasp trial from the command line."""

from __future__ import annotations

import argparse

from graspsim.cli._numbers import nonnegative_int, positive_float
from graspsim.cli._outputs import add_force_arg, claims_outputs
from graspsim.cli.live import LiveViewing, add_live_args
from graspsim.model.text import json_text
from graspsim.sim.engine import DEFAULT_ENGINE, ENGINES
from graspsim.types import GRASP_TYPES


def register(subparsers) -> None:
    """Add the ``trial`` sub-command."""
    p = subparsers.add_parser(
        "trial", help="run one physics grasp trial (close, lift, hold, six-direction test)",
        description="Pre-shape, approach, close and squeeze a hand on an object, lift it 10 cm, "
                    "hold 0.5 s, then push the object with m*a along +-x, +-y, +-z (gravity off; "
                    "hook grips: lift-and-hold only). Success: the object moves < 2 cm and "
                    "turns < 15 deg relative to the palm in every direction.")
    p.add_argument("--hand", help="hand name from models/ or a hand.yaml path")
    p.add_argument("--object", help="object name from objects/ or a path")
    p.add_argument("--grasp", help=f"grasp type: {', '.join(GRASP_TYPES)}")
    p.add_argument("--plan", metavar="SOURCE", default="library",
                   help="where the grasp comes from: rule (the rule-based plan), library (the "
                        "hand's shipped plan of this object and type when there is one, else "
                        "rule; the default), search (plan it now: kinematic search + physics "
                        "verification, seconds to a minute), library+search, or a plan FILE "
                        "from `graspsim plan` or an experiment's _plans/ (it gives hand, object "
                        "and grasp unless named)")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="physics engine (default pybullet; mujoco needs the graspsim[mujoco] "
                        "extra)")
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the pose jitter (default 0)")
    p.add_argument("--set", dest="values", action="append", default=[], metavar="NAME=VALUE",
                   help="set a trial or world parameter, repeatable (e.g. friction_scale=0.5, "
                        "accel=4.9); names, units and ranges: graspsim trial --parameters")
    p.add_argument("--accel", type=positive_float,
                   help="disturbance acceleration in m/s^2 (default 9.81; 0.5 as DRO-Grasp); "
                        "the same as --set accel=A")
    p.add_argument("--parameters", action="store_true",
                   help="list every parameter --set takes (unit, range, default) and exit")
    p.add_argument("--json", action="store_true", help="print the result as JSON only")
    p.add_argument("--rrd", metavar="PATH",
                   help="write the trial to a rerun recording (open with graspsim view PATH)")
    p.add_argument("--png", metavar="PATH",
                   help="write a picture of the grasp at the end of the squeeze")
    add_force_arg(p, "an existing --rrd or --png file")
    add_live_args(p)
    p.set_defaults(func=_trial)


def _request(args: argparse.Namespace):
    """The trial request the command line names (plan source, parameters)."""
    from graspsim.errors import GraspSimError, UnknownNameError
    from graspsim.sim.parameters import parse_assignment
    from graspsim.sim.request import TrialRequest, check_plan_source, is_plan_file

    source = check_plan_source(args.plan, "--plan")
    if is_plan_file(source):
        from graspsim.sim.plan_file import load_plan

        record = load_plan(source)
        args.hand = args.hand or record.hand
        args.object = args.object or record.object
        args.grasp = args.grasp or record.grasp_type
    for name in ("hand", "object", "grasp"):
        if not getattr(args, name):
            raise GraspSimError(f"trial: --{name} is required (or give --plan FILE)")
    if args.grasp not in GRASP_TYPES:
        raise UnknownNameError("grasp type", args.grasp, GRASP_TYPES)
    values = dict(parse_assignment(text) for text in args.values)
    if args.accel is not None:
        if "accel" in values and values["accel"] != args.accel:
            raise GraspSimError("trial: --accel and --set accel=... disagree; give one")
        values["accel"] = args.accel
    return TrialRequest.with_values(args.hand, args.object, args.grasp, args.seed, values,
                                    plan=source, engine=args.engine)


def parameters_text() -> str:
    """The table of parameters ``--set`` takes."""
    from graspsim.sim.parameters import PARAMETERS
    from graspsim.sim.request import WorldOverrides
    from graspsim.sim.trial import TrialConfig

    config, world = TrialConfig(), WorldOverrides()
    lines = [f"{'name':18} {'unit':7} {'range':>18}  {'default':>8}  what it sets"]
    for name, p in PARAMETERS.items():
        owner = config if p.target == "trial" else world
        lines.append(f"{name:18} {p.unit:7} {f'{p.low:g}..{p.high:g}':>18}  "
                     f"{getattr(owner, name):>8g}  {p.help}")
    return "\n".join(lines)


@claims_outputs("rrd", "png")
def _trial(args: argparse.Namespace) -> int:
    if args.parameters:
        print(parameters_text())
        return 0
    request = _request(args)
    with LiveViewing(args) as live:
        return _trial_with(args, request, live)


def _trial_with(args: argparse.Namespace, request, live: LiveViewing) -> int:
    from graspsim.sim.request import TrialRunner

    with TrialRunner() as runner:
        hand, obj = runner.hand(request.hand), runner.object(request.object)
        resolved = runner.resolve(request)
        recorder = None
        if args.rrd or args.png or live.target is not None:
            from graspsim.sim.trace import TraceRecorder

            recorder = TraceRecorder(runner.world(request))
        result = runner.run(request, observer=recorder.observer() if recorder else None,
                            resolved=resolved)
    wrote = [str(p) for p in (args.rrd, args.png) if p]
    if args.png:
        from graspsim.sim.render import panel, trial_picture, write_png

        verdict = "held" if result.success else f"failed: {result.reason}"
        title = (f"{hand.name} | {args.grasp.replace('_', ' ')} on {obj.name} | end of "
                 f"squeeze | {verdict}")
        write_png(args.png, panel(trial_picture(hand, obj, recorder.trace(), result), 800, 640,
                                  title))
    if recorder is not None and (args.rrd or live.target is not None):
        from graspsim.log.trial import write_trial_rrd

        write_trial_rrd(args.rrd, hand, recorder.trace(), result, obj, live=live.target,
                        announce=live.started)
    if args.json:
        out = result.to_dict()
        if resolved.path:
            out["plan_file"] = resolved.path
        if wrote:
            out["wrote"] = wrote
        print(json_text(out))
        return 0
    print(format_result(result))
    if wrote:
        print(f"wrote {' and '.join(wrote)}")
    return 0


def format_result(result) -> str:
    """A short human-readable table of a TrialResult."""
    verdict = "SUCCESS" if result.success else f"FAILED ({result.reason})"
    plan = f", {result.plan_source} plan {result.plan_id}" if result.plan_source else ""
    if result.engine != DEFAULT_ENGINE:
        plan += f", {result.engine}"
    lines = [f"{result.hand} / {result.object} / {result.grasp_type} (seed {result.seed}"
             f"{plan}): {verdict}",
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
