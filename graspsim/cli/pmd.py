"""``graspsim pmd ...``: Principal Motion Directions (seed 000) — synth, record, fit, report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graspsim.cli._numbers import (
    fraction,
    nonnegative_float,
    nonnegative_int,
    positive_float,
    positive_int,
)
from graspsim.errors import GraspSimError
from graspsim.model.text import json_text


def _params(args: argparse.Namespace):
    from graspsim.pmd.protocol import ProtocolParams

    return ProtocolParams(alpha=args.alpha, n=args.N, scale=args.scale, thin_deg=args.thin)


def _groups(text: str | None):
    from graspsim.pmd.protocol import JOINT_GROUPS, group

    if not text:
        return JOINT_GROUPS
    try:
        ids = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise GraspSimError(f"--groups: expected ids like 1,4,17, got {text!r}") from None
    return tuple(group(i) for i in ids)


def _protocol_args(p: argparse.ArgumentParser) -> None:
    from graspsim.pmd.protocol import SEED_ALPHA, SEED_N, SESSION_PARAMS, THIN_DEG

    p.add_argument("--alpha", type=positive_float, default=SEED_ALPHA,
                   help="Eq. (1) alpha (seed 0.8)")
    p.add_argument("--N", type=positive_float, default=SEED_N, help="Eq. (1) N (seed 3^13)")
    p.add_argument("--scale", type=positive_float, default=SESSION_PARAMS.scale,
                   help="multiplies the Eq. (1) sizes (default 1.5e-4: 183..225 samples a "
                        "group)")
    p.add_argument("--thin", type=nonnegative_float, default=THIN_DEG,
                   help="a frame counts when a joint moved this many degrees since the last "
                        "counted frame (5 raw counts without a calibration)")


def _synth(args: argparse.Namespace) -> int:
    from graspsim.pmd.synthetic import write_pmd_session

    out = Path(args.output)
    if out.exists() and any(out.iterdir()) and not args.force:
        raise GraspSimError(f"{out}: exists and is not empty; use --force to overwrite")
    info = write_pmd_session(out, args.subjects, args.seed, _params(args), args.rate,
                             args.prefix, args.enslaving)
    print(json_text(info) if args.json else
          f"wrote {info['files']} group recordings ({info['samples']} samples) for "
          f"{info['subjects']} subjects to {out}")
    return 0


def _record(args: argparse.Namespace) -> int:
    from graspsim.pmd.record import emulated_session, serial_session

    params, groups = _params(args), _groups(args.groups)
    out = None if args.quiet else sys.stderr
    if args.source == "emulate":
        info = emulated_session(args.output, params, groups, args.seed, args.rate, args.speed,
                                out, args.force)
    else:
        interactive = sys.stdin.isatty() and not args.no_wait
        info = serial_session(args.port, args.output, params, groups, args.calibration,
                              args.baud, args.rate, interactive, out, args.force)
    print(json_text(info) if args.json else
          f"wrote {len(info['groups'])} group recordings ({info['samples']} samples) to "
          f"{info['output']}")
    return 0


def _fit(args: argparse.Namespace) -> int:
    from graspsim.hands import load_hand
    from graspsim.mapping.joints import compile_mapping
    from graspsim.pmd.fit import fit_basis, load_samples

    mapping = compile_mapping(load_hand(args.hand))
    samples = load_samples(args.sessions, mapping.source_names, args.calibration)
    basis = fit_basis(mapping, samples, args.origin, args.coverage, limits=args.limits)
    basis.save(args.output, force=args.force)
    ex = basis.explained()
    info = {"output": args.output, "hand": basis.hand, "samples": basis.sample_count,
            "samples_read": basis.samples_read, "explained_3": round(float(ex[:3].sum()), 4),
            "out_of_limits": basis.out_of_limits}
    print(json_text(info) if args.json else
          f"wrote {args.output}: {basis.hand} PMD basis from {basis.sample_count} of "
          f"{basis.samples_read} samples (in limits); 3 PMDs hold {100 * ex[:3].sum():.2f} % "
          "of the variance")
    return 0


def _report(args: argparse.Namespace) -> int:
    from graspsim.pmd.basis import load_basis
    from graspsim.pmd.report import write_report

    basis = load_basis(args.basis)
    info = write_report(basis, args.output, heldout=args.heldout, force=args.force,
                        max_heldout=args.max_heldout)
    print(json_text(info) if args.json else f"wrote {info['markdown']} and "
          f"{len(info['figures'])} figures")
    return 0


def register(subparsers) -> None:
    """Add the ``pmd`` command group."""
    p = subparsers.add_parser("pmd", help="principal motion directions (seed 000): synth, "
                              "record, fit, report", description="Seed 000's PMD pipeline: "
                              "17-group glove sessions, mapping to a hand, PCA basis, report.")
    sub = p.add_subparsers(dest="pmd_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])

    s = sub.add_parser("synth", help="write a synthetic 17-group session (deterministic)")
    s.add_argument("-o", "--output", required=True, help="session folder to write")
    s.add_argument("--subjects", type=positive_int, default=3, help="subjects (default 3)")
    s.add_argument("--seed", type=nonnegative_int, default=13, help="seed (default 13)")
    s.add_argument("--rate", type=positive_float, default=100.0, help="glove rate (Hz)")
    s.add_argument("--prefix", default="p", help="subject name prefix (p01, p02, ...)")
    s.add_argument("--enslaving", type=fraction, default=None,
                   help="fix the share of curl fingers moved together have in common (0..1; "
                        "default: drawn per subject in 0.3-0.7)")
    _protocol_args(s)
    s.add_argument("--force", action="store_true", help="write into a non-empty folder")
    s.add_argument("--json", action="store_true", help="print JSON only")
    s.set_defaults(func=_synth)

    r = sub.add_parser("record", help="guided session: one recording per Table I group",
                       description="Prompts group by group ('move only: thumb + index'), "
                       "counts the frames that moved (thinning) and writes group_NN.csv.")
    src = r.add_mutually_exclusive_group(required=True)
    src.add_argument("--port", help="serial device of a CyberGlove")
    src.add_argument("--source", choices=("emulate",), help="an emulated glove on a pty")
    r.add_argument("-o", "--output", required=True, help="session folder")
    r.add_argument("--groups", help="comma-separated Table I ids (default all 17)")
    r.add_argument("--calibration", help="calibration YAML (thinning in degrees; copied)")
    r.add_argument("--baud", type=positive_int, default=115200,
                   help="serial speed (default 115200)")
    r.add_argument("--rate", type=positive_float, default=100.0, help="glove rate (Hz)")
    r.add_argument("--seed", type=nonnegative_int, default=0, help="emulated subject")
    r.add_argument("--speed", type=positive_float, default=1.0,
                   help="emulate: stream this many times faster than real time")
    r.add_argument("--no-wait", action="store_true", help="do not wait for Enter per group")
    r.add_argument("--quiet", action="store_true", help="no prompts or progress lines")
    r.add_argument("--force", action="store_true", help="overwrite group files")
    r.add_argument("--json", action="store_true", help="print JSON only")
    _protocol_args(r)
    r.set_defaults(func=_record)

    f = sub.add_parser("fit", help="fit a hand's PMD basis from sessions (npz + JSON)")
    f.add_argument("sessions", nargs="+", help="session folders or group recordings")
    f.add_argument("--hand", default="sah", help="any hand with a mapping section")
    f.add_argument("-o", "--output", required=True, help="basis folder, e.g. models/sah/pmd")
    f.add_argument("--origin", choices=("mode", "mean"), default="mode",
                   help="PMD origin: the most frequent posture (seed 000, default) or the mean")
    f.add_argument("--coverage", type=fraction, default=0.9, help="workspace box coverage")
    f.add_argument("--limits", choices=("clip", "drop"), default="clip",
                   help="mapped samples past a joint limit: clipped onto it (default) or dropped")
    f.add_argument("--calibration", help="calibration for raw recordings (default: "
                   "calibration.yaml beside each)")
    f.add_argument("--force", action="store_true", help="replace a basis already in the folder")
    f.add_argument("--json", action="store_true", help="print JSON only")
    f.set_defaults(func=_fit)

    rp = sub.add_parser("report", help="figures + markdown of a basis, next to seed 000")
    rp.add_argument("basis", help="basis folder (manifest.json + basis.npz)")
    rp.add_argument("-o", "--output", required=True, help="report folder (PNGs + report.md)")
    rp.add_argument("--heldout", nargs="*", default=None,
                    help="held-out grasp recordings for the reconstruction curve (default: "
                         "the shipped recordings/synthetic)")
    rp.add_argument("--max-heldout", type=positive_int, default=None,
                    help="use at most this many held-out files")
    rp.add_argument("--force", action="store_true", help="replace an existing report")
    rp.add_argument("--json", action="store_true", help="print JSON only")
    rp.set_defaults(func=_report)
