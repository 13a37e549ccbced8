"""The ``graspsim`` command.

Every sub-command's argparse lives in this package, one module per command group with a
``register(subparsers)`` function; this file only wires them together and turns user
mistakes (``GraspSimError``) into one line on stderr and exit code 2. Nothing else in
graspsim imports this package (only ``__main__`` and the console script).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from graspsim import __version__
from graspsim.errors import GraspSimError

#: Modules that define ``register(subparsers)``, in the order ``--help`` lists them.
COMMAND_MODULES = (
    "graspsim.cli.hands",
    "graspsim.cli.objects",
    "graspsim.cli.trial",
    "graspsim.cli.plan",
    "graspsim.cli.glove",
    "graspsim.cli.classify",
    "graspsim.cli.map",
    "graspsim.cli.run",
    "graspsim.cli.demo",
    "graspsim.cli.view",
    "graspsim.cli.pmd",
    "graspsim.cli.experiment",
)


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit code 2)."""

    def error(self, message: str):
        """Print ``PROG: error: MESSAGE`` and exit 2 (no usage block)."""
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every available sub-command."""
    parser = OneLineParser(
        prog="graspsim",
        description=(
            "Glove-driven grasp planning for robot hands in PyBullet: hands and objects as "
            "data, physics grasp trials, CyberGlove input, grasp-type recognition, rerun logs."
        ),
    )
    parser.add_argument("--version", action="version", version=f"graspsim {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", dest="engine_verbose",
                        help="show the physics engine's own messages (b3Warning lines)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point: parse arguments, run the command, map user errors to exit code 2."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:2] == ["map", "tune"]:  # argparse would take "tune" for map's recording path
        argv = ["map-tune", *argv[2:]]
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    if getattr(args, "engine_verbose", False):
        os.environ["GRASPSIM_VERBOSE"] = "1"
    from graspsim.safety import interrupt_signals, signal_name

    try:
        with interrupt_signals():  # SIGTERM and SIGHUP end as cleanly as Ctrl-C
            result = args.func(args)
            sys.stdout.flush()
    except GraspSimError as exc:
        print(f"graspsim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        kept = getattr(exc, "kept", "")
        print(f"graspsim: interrupted ({signal_name(exc)})" + (f"; {kept}" if kept else ""),
              file=sys.stderr)
        return 130
    except BrokenPipeError:  # ``graspsim ... | head`` closed our stdout: quietly stop
        _silence_stdout()
        return 0
    return int(result or 0)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no real file descriptor (tests capture stdout)
        pass
