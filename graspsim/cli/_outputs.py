"""Output claims for commands: an existing output is replaced only with --force, and each
output has one writer at a time (graspsim.safety.claim_output)."""

from __future__ import annotations

import argparse
import contextlib
import functools
from collections.abc import Callable

from graspsim.safety import claim_output

Command = Callable[[argparse.Namespace], int]


def add_force_arg(parser: argparse.ArgumentParser, what: str = "an existing output") -> None:
    """Add ``--force``: replace ``what`` instead of refusing it."""
    parser.add_argument("--force", action="store_true", help=f"replace {what}")


def claims_outputs(*dests: str, folder: bool = False) -> Callable[[Command], Command]:
    """Run a command holding a claim on each output its arguments name (files, or with
    ``folder`` folders that must be empty): refused before any work when one exists and
    ``--force`` is not given, or when another graspsim is writing it."""
    def decorate(command: Command) -> Command:
        @functools.wraps(command)
        def run(args: argparse.Namespace) -> int:
            with contextlib.ExitStack() as claims:
                for dest in dests:
                    path = getattr(args, dest, None)
                    if path:
                        claims.enter_context(claim_output(
                            path, force=args.force, folder=folder,
                            outputs=None if folder else ()))
                return command(args)
        return run
    return decorate
