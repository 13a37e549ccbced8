"""The live-viewing flags shared by ``run``, ``demo`` and ``trial``.

``--view`` (native viewer; the web viewer when there is no display), ``--connect URL``
(a viewer or server already running) and ``--serve-web [PORT]`` (rerun's web viewer on
localhost); any of them goes with ``--rrd``, which is then written exactly as without.
"""

from __future__ import annotations

import argparse
import sys
import time

from graspsim.cli._numbers import nonnegative_float
from graspsim.errors import GraspSimError


def add_live_args(p: argparse.ArgumentParser) -> None:
    """Add --view / --connect / --serve-web (one of them) and --grpc-port, --linger."""
    from graspsim.log.live import DEFAULT_GRPC_PORT, DEFAULT_WEB_PORT

    group = p.add_mutually_exclusive_group()
    group.add_argument("--view", action="store_true",
                       help="stream live to a native rerun viewer started here (the web viewer "
                            "when there is no display)")
    group.add_argument("--connect", metavar="URL",
                       help="stream live to a rerun viewer or server already running, e.g. "
                            "rerun+http://labpc:9876/proxy (start one with `rerun`)")
    group.add_argument("--serve-web", nargs="?", const=str(DEFAULT_WEB_PORT), metavar="PORT",
                       help=f"serve rerun's web viewer on localhost (port {DEFAULT_WEB_PORT} "
                            "unless given) and print its URL")
    p.add_argument("--grpc-port", default=None, metavar="PORT",
                   help=f"--serve-web / --view: the gRPC port (default {DEFAULT_GRPC_PORT}, or "
                        "a free one if that is taken)")
    p.add_argument("--linger", type=nonnegative_float, default=None, metavar="S",
                   help="--serve-web: keep serving this long after the session ends (default: "
                        "until Ctrl-C on a terminal, not at all otherwise)")


def _port(text: str | None, flag: str) -> int | None:
    from graspsim.log.live import check_port

    if text is None:
        return None
    try:
        value = int(text)
    except ValueError:
        raise GraspSimError(f"{flag}: {text!r} is not a TCP port (expected 1..65535)") from None
    return check_port(value, flag)


def live_target(args: argparse.Namespace):
    """The LiveTarget the flags ask for (None: file only); one line on stderr on fallback."""
    from graspsim.log.live import DEFAULT_GRPC_PORT, LiveTarget, free_port, has_display

    grpc = _port(args.grpc_port, "--grpc-port")
    web = _port(args.serve_web, "--serve-web")
    if args.connect:
        return LiveTarget("connect", url=args.connect)
    if args.view and has_display():
        return LiveTarget("spawn", grpc_port=grpc or DEFAULT_GRPC_PORT)
    if args.view:
        print("graspsim: no display (DISPLAY and WAYLAND_DISPLAY unset): serving the web viewer "
              "instead of opening the native one", file=sys.stderr)
        web = _port(str(_default_web()), "--serve-web")
    if web is None:
        return None
    if grpc is None:
        grpc = DEFAULT_GRPC_PORT if _is_free(DEFAULT_GRPC_PORT) else free_port()
    return LiveTarget("serve-web", web_port=web, grpc_port=grpc)


def _default_web() -> int:
    from graspsim.log.live import DEFAULT_WEB_PORT

    return DEFAULT_WEB_PORT


def _is_free(port: int) -> bool:
    from graspsim.log.live import check_free

    try:
        check_free(port, "port")
    except GraspSimError:
        return False
    return True


class LiveViewing:
    """The live part of one command: ``target`` for the runner, ``started`` to announce it.

    Used as a context manager around the session: on a normal end it keeps a --serve-web
    viewer up for --linger (or until Ctrl-C), and it always stops the server it started.
    """

    def __init__(self, args: argparse.Namespace):
        self.args = args
        self.target = live_target(args)
        self.streams: list = []

    def started(self, stream) -> None:
        """Say where the live session can be watched (stderr, so --json stays JSON only)."""
        self.streams.append(stream)
        print(stream.describe(), file=sys.stderr, flush=True)

    def __enter__(self) -> LiveViewing:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                sys.stdout.flush()
                for stream in self.streams:
                    self._wait(stream)
        finally:
            for stream in self.streams:
                stream.stop()

    def _wait(self, stream) -> None:
        if stream.web_url is None:
            return
        seconds = self.args.linger
        if seconds is None:
            seconds = float("inf") if sys.stdin.isatty() else 0.0
        if seconds <= 0:
            return
        until = "Ctrl-C" if seconds == float("inf") else f"{seconds:g} s or Ctrl-C"
        print(f"session over; the web viewer stays at {stream.web_url} until {until}",
              file=sys.stderr, flush=True)
        end = time.monotonic() + seconds
        try:
            while time.monotonic() < end:
                time.sleep(min(0.5, max(0.0, end - time.monotonic())))
        except KeyboardInterrupt:
            pass
