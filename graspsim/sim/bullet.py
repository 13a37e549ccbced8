"""The pybullet module and a quiet DIRECT connection.

pybullet prints its build time on stdout (at C level) when a client connects; that would
spoil machine-readable ``--json`` output, so ``connect_direct`` silences file descriptor 1
for the duration of the call.
"""

from __future__ import annotations

import contextlib
import os
import sys

import pybullet
import pybullet_data  # noqa: F401  (re-exported for callers that need plane.urdf etc.)

__all__ = ["pybullet", "pybullet_data", "connect_direct", "quiet_stdout"]


@contextlib.contextmanager
def quiet_stdout():
    """Redirect the process-level stdout to /dev/null inside the block."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def connect_direct() -> int:
    """Open a new headless physics client and return its id."""
    with quiet_stdout():
        client = pybullet.connect(pybullet.DIRECT)
    if client < 0:
        from graspsim.errors import SimulationError

        raise SimulationError("pybullet could not open a DIRECT client")
    return client
