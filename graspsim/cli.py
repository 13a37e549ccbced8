"""The ``graspsim`` command.

Each sub-package contributes its sub-commands through a ``register(subparsers)`` function in
its own ``cli`` module; this file only wires them together and turns user mistakes
(``GraspSimError``) into one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from graspsim import __version__
from graspsim.errors import GraspSimError

#: Modules that define ``register(subparsers)``; a missing one is simply not offered.
COMMAND_MODULES = (
    "graspsim.hands.cli",
    "graspsim.scene.cli",
    "graspsim.sim.cli",
    "graspsim.glove.cli",
    "graspsim.classify.cli",
    "graspsim.pipeline_cli",
    "graspsim.experiments.cli",
)


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every available sub-command."""
    parser = argparse.ArgumentParser(
        prog="graspsim",
        description=(
            "Glove-driven grasp planning for robot hands in PyBullet: hands and objects as "
            "data, physics grasp trials, CyberGlove input, grasp-type recognition, rerun logs."
        ),
    )
    parser.add_argument("--version", action="version", version=f"graspsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in COMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name and module_name.startswith(exc.name):
                continue
            raise
        module.register(sub)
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
    try:
        result = args.func(args)
    except GraspSimError as exc:
        print(f"graspsim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("graspsim: interrupted", file=sys.stderr)
        return 130
    return int(result or 0)
