"""``graspsim view``: open the rerun viewer on a recording."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graspsim.errors import GraspSimError, UnknownNameError


def register(subparsers) -> None:
    """Add ``view`` to the graspsim command."""
    p = subparsers.add_parser(
        "view", help="open the rerun viewer on a recording (.rrd)",
        description="Open the rerun viewer on a .rrd file written by --rrd or the demo. "
                    "Without a display (no DISPLAY / WAYLAND_DISPLAY) the native viewer cannot "
                    "open: one line says so and the exit code is 2.")
    p.add_argument("path", help="the .rrd file")
    p.set_defaults(func=_view)


def _view(args: argparse.Namespace) -> int:
    import shutil
    import subprocess

    from graspsim.log.live import has_display

    path = Path(args.path)
    if not path.is_file():
        raise UnknownNameError("recording file", str(path), [])
    if not has_display():
        raise GraspSimError(f"{path}: no display here (DISPLAY and WAYLAND_DISPLAY unset), so "
                            "the native viewer cannot open; copy the file to a machine with a "
                            "display and run `rerun FILE` there, or stream a session to a browser "
                            "with `graspsim run/demo --serve-web`")
    exe = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    if not Path(exe).exists():
        raise GraspSimError("the rerun viewer is not installed (pip install rerun-sdk)")
    return subprocess.call([exe, str(path)])
