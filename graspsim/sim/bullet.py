"""The pybullet module, imported quietly, and a quiet DIRECT connection.

pybullet writes a "pybullet build time" banner through C stdio when it is imported (on
stderr with this wheel; other builds print on stdout, or at connect). Noise on either stream
spoils machine-readable output and CLI messages, so this module imports pybullet, and
``connect_direct`` connects, with file descriptors 1 and 2 pointed at /dev/null, flushing C
stdio before giving them back.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys

__all__ = ["pybullet", "pybullet_data", "connect_direct", "load_urdf", "quiet_output",
           "quiet_stdout", "verbose", "vhacd"]


def _libc_fflush() -> None:
    """Flush every C stdio stream (pybullet writes through printf)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask: nothing buffered there to flush
        return


@contextlib.contextmanager
def quiet_output():
    """Redirect the process-level stdout and stderr to /dev/null inside the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        _libc_fflush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet_output():
    import pybullet
    import pybullet_data  # noqa: F401  (re-exported for callers that need plane.urdf etc.)


def connect_direct() -> int:
    """Open a new headless physics client and return its id."""
    with quiet_output():
        client = pybullet.connect(pybullet.DIRECT)
    if client < 0:
        from graspsim.errors import SimulationError

        raise SimulationError("pybullet could not open a DIRECT client")
    return client


def verbose() -> bool:
    """True when the user asked for the engine's own messages (``graspsim -v``)."""
    return os.environ.get("GRASPSIM_VERBOSE", "") not in ("", "0")


def load_urdf(*args, **kwargs) -> int:
    """``pybullet.loadURDF`` without its ``b3Warning`` lines ("No inertial data for link")
    on the user's terminal, unless verbose."""
    if verbose():
        return pybullet.loadURDF(*args, **kwargs)
    with quiet_output():
        return pybullet.loadURDF(*args, **kwargs)


def vhacd(source: str, target: str, log: str, resolution: int) -> None:
    """pybullet's V-HACD: the convex parts of the OBJ mesh ``source`` written to ``target``."""
    with quiet_output():
        pybullet.vhacd(source, target, log, resolution=resolution, maxNumVerticesPerCH=64,
                       concavity=0.0025, pca=0, mode=0, convexhullApproximation=1)


#: Older name of :func:`quiet_output`.
quiet_stdout = quiet_output
