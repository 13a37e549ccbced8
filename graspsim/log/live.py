"""Where a rerun recording goes while it is written: a file, a live viewer, or both.

A :class:`LiveTarget` names one live destination, chosen on the command line:

- ``spawn``: start the native rerun viewer (needs a display) and stream to it;
- ``connect``: stream to a viewer or server already running (``rerun+http://HOST:PORT/proxy``);
- ``serve-web``: host a gRPC server on loopback and rerun's web viewer on
  ``http://127.0.0.1:PORT``, so a browser on this machine (or through an SSH tunnel) watches.
  Both run in a ``rerun --serve-web`` child process, so they outlive the recording (a browser
  opened after the session still gets all of it) until :meth:`LiveStream.stop`.

:func:`attach_sinks` gives a recording stream its sinks in one ``set_sinks`` call: a
``FileSink`` for the .rrd (when a path is given) next to the live one, so the file is written
exactly as without streaming and is complete when the stream ends (a viewer that goes away
half-way only stops the live copy). Bad input (an URL nobody answers, a port in use) raises a
:class:`~graspsim.errors.GraspSimError` before anything is logged.
"""

from __future__ import annotations

import atexit
import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote, urlsplit

import rerun as rr

from graspsim.errors import GraspSimError

#: Ports used when the user names none (rerun's own defaults).
DEFAULT_GRPC_PORT = 9876
DEFAULT_WEB_PORT = 9090
#: The address every server started here listens on.
LOOPBACK = "127.0.0.1"
_SCHEMES = ("rerun", "rerun+http", "rerun+https")
MODES = ("spawn", "connect", "serve-web")


@dataclass(frozen=True)
class LiveTarget:
    """One live destination: ``mode`` in MODES, with its URL or ports."""

    mode: str
    url: str | None = None  # connect: the viewer's or server's gRPC URL
    web_port: int = DEFAULT_WEB_PORT  # serve-web: the web viewer's HTTP port
    grpc_port: int = DEFAULT_GRPC_PORT  # serve-web: the gRPC server; spawn: the viewer's port

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise GraspSimError(f"live viewing: mode {self.mode!r}; expected one of "
                                f"{', '.join(MODES)}")
        if self.mode == "connect":
            parse_grpc_url(self.url or "")
        for name in ("web_port", "grpc_port"):
            check_port(getattr(self, name), f"--{name.replace('_', '-')}")


@dataclass
class LiveStream:
    """What :func:`attach_sinks` started: where to look, and how to say so in one line."""

    target: LiveTarget
    grpc_url: str  # the gRPC URL the data goes to (or is served at)
    web_url: str | None = None  # serve-web: the page to open in a browser
    server: subprocess.Popen | None = field(default=None, repr=False)  # serve-web's child

    def stop(self) -> None:
        """Stop the web viewer's server process, if this stream started one (idempotent)."""
        if self.server is not None and self.server.poll() is None:
            self.server.terminate()
            try:
                self.server.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.server.kill()
                self.server.wait()
        self.server = None

    def describe(self) -> str:
        """One line telling the user where the live session can be watched."""
        if self.web_url:
            return f"live: rerun web viewer at {self.web_url}"
        if self.target.mode == "spawn":
            return f"live: streaming to the native rerun viewer ({self.grpc_url})"
        return f"live: streaming to {self.grpc_url}"


def check_port(port: int, what: str = "port") -> int:
    """A TCP port number 1..65535, else a GraspSimError naming ``what``."""
    if isinstance(port, bool) or not isinstance(port, int) or not 1 <= port <= 65535:
        raise GraspSimError(f"{what}: {port!r} is not a TCP port (expected 1..65535)")
    return port


def parse_grpc_url(url: str) -> tuple[str, int]:
    """(host, port) of a rerun gRPC URL ``rerun+http://HOST:PORT/proxy``, else GraspSimError."""
    parts = urlsplit(url)
    expected = "expected rerun+http://HOST:PORT/proxy (or rerun:// / rerun+https://)"
    if parts.scheme not in _SCHEMES or not parts.hostname:
        raise GraspSimError(f"--connect {url!r}: not a rerun gRPC URL; {expected}")
    try:
        port = parts.port
    except ValueError:
        raise GraspSimError(f"--connect {url!r}: bad port; {expected}") from None
    if parts.path.rstrip("/") != "/proxy":
        raise GraspSimError(f"--connect {url!r}: the path must be /proxy; {expected}")
    if port is None:
        port = 443 if parts.scheme in ("rerun", "rerun+https") else 80
    return parts.hostname, port


def check_reachable(url: str, timeout: float = 2.0) -> None:
    """Raise a GraspSimError unless something accepts TCP connections at the URL's address."""
    host, port = parse_grpc_url(url)
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise GraspSimError(f"--connect {url}: no rerun viewer or server answers at "
                            f"{host}:{port} ({reason}); start one there with `rerun` "
                            f"(or `rerun --serve-grpc`)") from None


def check_free(port: int, what: str) -> None:
    """Raise a GraspSimError if ``port`` cannot be bound on the loopback address."""
    check_port(port, what)
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((LOOPBACK, port))
        except OSError as exc:
            raise GraspSimError(f"{what} {port}: cannot listen on {LOOPBACK}:{port} "
                                f"({exc.strerror or exc}); choose another port") from None


def free_port() -> int:
    """A TCP port free on the loopback address right now (for tests and benchmarks)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        return int(s.getsockname()[1])


def has_display() -> bool:
    """Whether a native viewer window can open here (X11/Wayland on Linux; always elsewhere)."""
    if sys.platform.startswith("linux") or "bsd" in sys.platform:
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def web_viewer_url(web_port: int, grpc_url: str) -> str:
    """The page of rerun's web viewer at ``web_port`` that connects to ``grpc_url``."""
    return f"http://{LOOPBACK}:{web_port}/?url={quote(grpc_url, safe='')}"


def rerun_executable() -> str:
    """The ``rerun`` binary shipped with rerun-sdk (not its Python wrapper, which would
    leave the binary running when stopped), else the one on PATH."""
    import importlib.util

    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin:
        name = "rerun.exe" if sys.platform.startswith("win") else "rerun"
        binary = Path(spec.origin).parent / name
        if binary.is_file():
            return str(binary)
    exe = shutil.which("rerun")
    if not exe:
        raise GraspSimError("the rerun viewer is not installed (pip install rerun-sdk)")
    return exe


def start_web_server(grpc_port: int, web_port: int, timeout: float = 20.0) -> subprocess.Popen:
    """Start ``rerun --serve-web`` on loopback; return once its gRPC port accepts connections."""
    check_free(grpc_port, "--grpc-port")
    check_free(web_port, "--serve-web")
    proc = subprocess.Popen(
        [rerun_executable(), "--serve-web", "--bind", LOOPBACK, "--port", str(grpc_port),
         "--web-viewer-port", str(web_port)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    atexit.register(_terminate, proc)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            err = (proc.stderr.read() or b"").decode(errors="replace").strip().splitlines()
            raise GraspSimError(f"--serve-web {web_port}: rerun's web viewer did not start "
                                f"({err[-1] if err else f'exit {proc.returncode}'})")
        try:
            with socket.create_connection((LOOPBACK, grpc_port), timeout=0.5), \
                    socket.create_connection((LOOPBACK, web_port), timeout=0.5):
                return proc
        except OSError:
            time.sleep(0.1)
    _terminate(proc)
    raise GraspSimError(f"--serve-web {web_port}: rerun's web viewer did not answer within "
                        f"{timeout:g} s")


def _terminate(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()


def attach_sinks(rec: rr.RecordingStream, path: str | Path | None,
                 target: LiveTarget | None) -> LiveStream | None:
    """Give ``rec`` its sinks: the .rrd at ``path`` (if any) and the live ``target`` (if any).

    Raises GraspSimError when neither is given, when ``connect``'s URL does not answer, or
    when a port to serve on is taken.
    """
    sinks: list = [rr.FileSink(str(path))] if path is not None else []
    if target is None:
        if not sinks:
            raise GraspSimError("a rerun recording needs a file (--rrd) or a live viewer")
        rec.set_sinks(*sinks)
        return None
    web_url, server = None, None
    if target.mode == "connect":
        url = str(target.url)
        check_reachable(url)
    elif target.mode == "spawn":
        url = f"rerun+http://{LOOPBACK}:{target.grpc_port}/proxy"
        rr.spawn(port=target.grpc_port, connect=False, hide_welcome_screen=True)
    else:  # serve-web
        url = f"rerun+http://{LOOPBACK}:{target.grpc_port}/proxy"
        server = start_web_server(target.grpc_port, target.web_port)
        web_url = web_viewer_url(target.web_port, url)
    rec.set_sinks(*sinks, rr.GrpcSink(url))
    return LiveStream(target, url, web_url, server)
