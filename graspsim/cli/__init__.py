"""The ``graspsim`` command.

Every sub-command's argparse lives in this package, one module per command group with a
``register(subparsers)`` function; this file only wires them together and turns user
mistakes (``GraspSimError``) and refusals of the system (a read-only folder, a full disk:
``OSError``) into one line on stderr and exit code 2. A command stopped by a signal exits
with 128 + the signal's number (Ctrl-C 130, SIGTERM 143, SIGHUP 129). Nothing else in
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
    "graspsim.cli.design",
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
        _group_parser(parser, args).print_help()
        return 2
    if getattr(args, "engine_verbose", False):
        os.environ["GRASPSIM_VERBOSE"] = "1"
    from graspsim.safety import exit_code, interrupt_signals, signal_name

    with interrupt_signals():  # SIGTERM and SIGHUP end as cleanly as Ctrl-C (the first one)
        try:
            result = args.func(args)
            sys.stdout.flush()
        except GraspSimError as exc:
            print(f"graspsim: error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt as exc:
            kept = getattr(exc, "kept", "")
            print(f"graspsim: interrupted ({signal_name(exc)})" + (f"; {kept}" if kept else ""),
                  file=sys.stderr)
            return exit_code(exc)
        except BrokenPipeError:  # ``graspsim ... | head`` closed our stdout: quietly stop
            _silence_stdout()
            return 0
        except OSError as exc:  # the system refused: read-only folder, disk full, no such path
            print(f"graspsim: error: {os_error_text(exc)}", file=sys.stderr)
            return 2
    return int(result or 0)


def os_error_text(exc: OSError) -> str:
    """One line for an OSError: the file it concerns and the system's reason."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    where = exc.filename if exc.filename is not None else ""
    if exc.filename2 is not None:
        where = f"{where} -> {exc.filename2}"
    return f"{where}: {reason}" if where else reason


def _group_parser(parser: argparse.ArgumentParser,
                  args: argparse.Namespace) -> argparse.ArgumentParser:
    """The parser of the command group named without a sub-command (``graspsim experiment``),
    else the top-level one."""
    command = getattr(args, "command", None)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            return action.choices[command]
    return parser


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no real file descriptor (tests capture stdout)
        pass
