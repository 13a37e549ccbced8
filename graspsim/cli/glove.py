"""``graspsim glove ...``: emulate, record, replay, calibrate, synth."""

from __future__ import annotations

import argparse
import sys

from graspsim.cli._inputs import add_range_arg
from graspsim.cli._numbers import fraction, nonnegative_int, positive_float, positive_int
from graspsim.cli._outputs import add_force_arg, claims_outputs
from graspsim.model.text import json_text


def register(subparsers) -> None:
    """Add the ``glove`` command group."""
    p = subparsers.add_parser("glove", help="glove input (CyberGlove, stretch glove): emulate, "
                              "record, replay, calibrate, synthesise, personalise",
                              description="Glove input: live serial glove, emulated glove on a "
                              "pty, recordings, calibration, synthetic subjects; the stretch "
                              "glove of seed 001 (--glove stretch, docs/stretch-glove.md).")
    sub = p.add_subparsers(dest="glove_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])

    e = sub.add_parser("emulate", help="emulated glove on a pseudo-terminal",
                       description="Open a pty that speaks the CyberGlove protocol (G, S, "
                       "Ctrl-C, t). Prints the device path as the first line on stdout.")
    e.add_argument("--glove", choices=("cyberglove", "stretch"), default="cyberglove",
                   help="glove family to emulate (stretch: seed 001, docs/stretch-glove.md)")
    e.add_argument("--recording", help="raw recording to play (default: synthetic data)")
    e.add_argument("--sensors", type=int, choices=(18, 22), default=22,
                   help="CyberGlove model: 18 or 22 sensors (default 22)")
    e.add_argument("--rate", type=positive_float, default=None,
                   help="stream rate in Hz (default 100; the stretch glove 60)")
    e.add_argument("--status", action="store_true", help="send the status byte")
    e.add_argument("--corrupt", type=fraction, default=0.0,
                   help="probability a record is corrupted")
    e.add_argument("--drop", type=fraction, default=0.0, help="probability a record is dropped")
    e.add_argument("--stall-after", type=positive_float, default=None, metavar="S",
                   help="stop sending data after S seconds of streaming")
    e.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the synthetic data and of --corrupt/--drop (default 0)")
    e.add_argument("--duration", type=positive_float, default=None,
                   help="exit after this many seconds")
    e.set_defaults(func=_emulate)

    r = sub.add_parser("record", help="record frames from a glove to a file",
                       description="Record from a serial glove (or emulator) to graspsim CSV.")
    r.add_argument("--port", required=True, help="serial device, e.g. /dev/ttyUSB0 or a pty")
    r.add_argument("--glove", choices=("cyberglove", "stretch"), default="cyberglove",
                   help="glove family on the port (default cyberglove)")
    g = r.add_mutually_exclusive_group(required=True)
    g.add_argument("--frames", type=positive_int, help="stop after this many frames")
    g.add_argument("--seconds", type=positive_float, help="stop after this many seconds")
    r.add_argument("-o", "--output", required=True,
                   help="recording to write (.csv, flushed every frame)")
    r.add_argument("--force", action="store_true", help="replace an existing output file")
    r.add_argument("--baud", type=positive_int, default=115200,
                   help="serial speed (default 115200)")
    r.add_argument("--rate", type=positive_float, default=None,
                   help="set the glove sample rate (Hz)")
    r.add_argument("--mode", choices=("stream", "poll"), default="stream",
                   help="stream: the glove sends continuously (S); poll: one G per frame")
    r.add_argument("--timeout", type=positive_float, default=2.0,
                   help="seconds without data = error")
    r.add_argument("--calibration", help="calibration YAML: write radians instead of raw")
    r.add_argument("--json", action="store_true", help="print a JSON summary")
    r.set_defaults(func=_record)

    p_replay = sub.add_parser("replay", help="summarise a recording",
                              description="Read a recording (graspsim CSV, .npz, or any text "
                              "file with --column-map) and print a summary.")
    p_replay.add_argument("file", help="recording to read")
    p_replay.add_argument("--column-map", help="column-map YAML for third-party text files")
    p_replay.add_argument("--lenient", action="store_true", help="skip malformed lines")
    add_range_arg(p_replay)
    p_replay.add_argument("--json", action="store_true", help="print JSON only")
    p_replay.set_defaults(func=_replay)

    c = sub.add_parser("calibrate", help="fit a calibration from a calibration recording",
                       description="Fit gain/offset per sensor plus the thumb cross-coupling "
                       "term from a recording whose label column names the pose.")
    c.add_argument("recording", help="labelled calibration recording (raw values)")
    c.add_argument("-o", "--output", required=True, help="calibration YAML to write")
    add_force_arg(c, "an existing calibration file")
    c.add_argument("--column-map", help="column-map YAML for third-party text files")
    add_range_arg(c)
    c.add_argument("--json", action="store_true", help="print JSON only")
    c.set_defaults(func=_calibrate)

    s = sub.add_parser("synth", help="write a synthetic recording set",
                       description="Synthetic subjects x grasp types x trials, plus a "
                       "calibration recording and fitted calibration per subject.")
    s.add_argument("--subjects", type=positive_int, default=8, help="subjects (default 8)")
    s.add_argument("--trials", type=positive_int, default=10,
                   help="trials per subject and grasp type (default 10)")
    s.add_argument("--seed", type=nonnegative_int, default=2004, help="seed (default 2004)")
    s.add_argument("--rate", type=positive_float, default=50.0,
                   help="sample rate in Hz (default 50)")
    s.add_argument("--prefix", default="s",
                   help="subject name prefix (default s: s01, s02, ...)")
    s.add_argument("-o", "--output", required=True, help="folder to write the set into")
    add_force_arg(s, "files in a folder that is not empty")
    s.add_argument("--json", action="store_true", help="print JSON only")
    s.set_defaults(func=_synth)

    from graspsim.cli.stretch import register_glove_commands

    register_glove_commands(sub)


def _replay(args: argparse.Namespace) -> int:
    from graspsim.glove.recording_io import read_recording, summarize

    rec = read_recording(args.file, column_map=args.column_map, lenient=args.lenient,
                         allow_out_of_range=args.allow_out_of_range)
    summary = summarize(rec)
    if args.json:
        print(json_text(summary))
    else:
        for key, value in summary.items():
            print(f"{key}: {value}")
    return 0


@claims_outputs("output")
def _calibrate(args: argparse.Namespace) -> int:
    from graspsim.glove.calibration import Calibration
    from graspsim.glove.recording_io import read_recording

    rec = read_recording(args.recording, column_map=args.column_map,
                         allow_out_of_range=args.allow_out_of_range)
    cal = Calibration.fit(rec)
    cal.save(args.output)
    info = {"output": args.output, "channels": len(cal.channels), **cal.meta}
    print(json_text(info) if args.json else
          f"wrote {args.output}: {len(cal.channels)} channels, poses {', '.join(cal.meta['poses'])}"
          f", rms residual {cal.meta['rms_residual_deg']:.2f} deg")
    return 0


@claims_outputs("output", folder=True)
def _synth(args: argparse.Namespace) -> int:
    from graspsim.glove.synthetic import write_synthetic_set

    info = write_synthetic_set(args.output, args.subjects, args.trials, args.seed, args.rate,
                               args.prefix)
    print(json_text(info) if args.json else
          f"wrote {info['files']} files for {info['subjects']} subjects to {args.output}")
    return 0


def _emulate(args: argparse.Namespace) -> int:
    """Foreground emulator: the pty path first on stdout, then serve until stopped."""
    if args.glove == "stretch":
        from graspsim.glove.stretch_emulator import run_stretch_emulator_cli

        return run_stretch_emulator_cli(args)
    if args.rate is None:
        args.rate = 100.0
    import signal
    import threading

    import numpy as np

    from graspsim.errors import GloveError
    from graspsim.glove.emulator import GloveEmulator
    from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS

    rng = np.random.default_rng(args.seed)
    values = None
    if args.recording:
        from graspsim.glove.angles import to_radians
        from graspsim.glove.calibration import Calibration
        from graspsim.glove.recording_io import read_recording

        rec = read_recording(args.recording)
        values = rec.values if rec.units == "raw" else Calibration.nominal(rec.channels).to_raw(
            to_radians(rec.values, rec.units))
        if rec.channels not in (CYBERGLOVE22_CHANNELS, CYBERGLOVE18_CHANNELS):
            raise GloveError(f"{args.recording}: emulator plays CyberGlove-18/22 recordings only")
    emu = GloveEmulator(values, args.sensors, args.rate, args.status, args.corrupt, args.drop,
                        args.stall_after, rng)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    with emu:
        print(emu.port, flush=True)
        print(f"emulating a {args.sensors}-sensor CyberGlove at {args.rate:g} Hz on {emu.port}"
              " (Ctrl-C to stop)", file=sys.stderr, flush=True)
        stop.wait(args.duration)
    print(f"sent {emu.sent} records ({emu.corrupted} corrupted, {emu.dropped} dropped)",
          file=sys.stderr)
    return 0


def _record(args: argparse.Namespace) -> int:
    from graspsim.glove.record import record
    from graspsim.safety import claim_output

    with claim_output(args.output, force=args.force):
        info = record(args.port, args.output, args.frames, args.seconds, args.baud, args.rate,
                      args.mode, args.timeout, args.calibration, args.glove)
    if args.json:
        print(json_text(info))
    else:
        print(f"recorded {info['frames']} frames ({info['sensors']} sensors) to {args.output}; "
              f"dropped {info['dropped']}, resyncs {info['resyncs']}")
        print(f"wrote {args.output}")
    return 0
