"""Workers that die with their parent: no orphaned worker outlives a ``kill -9`` of its run.

:func:`die_with_parent` is called first thing in a worker process. On Linux it asks the kernel
to send the worker SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``); on every
platform a daemon thread also checks ``os.getppid()`` and ends the worker when the parent is
gone (reparented to init or a subreaper), in case the prctl call is not available.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1


def _prctl_pdeathsig(signum: int) -> bool:
    """Ask Linux to send ``signum`` to this process when its parent thread dies."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(signum), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _end_self() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def _watch(parent: int, interval: float) -> None:
    while True:
        if os.getppid() != parent:
            _end_self()
        time.sleep(interval)


def die_with_parent(parent: int | None = None, interval: float = 1.0,
                    use_prctl: bool = True) -> bool:
    """End this process (SIGKILL) when ``parent`` (default: the current parent) dies.

    Returns whether the kernel will do it (prctl set); the watchdog thread runs either way.
    """
    parent = os.getppid() if parent is None else parent
    armed = use_prctl and _prctl_pdeathsig(signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the prctl took effect
        _end_self()
    threading.Thread(target=_watch, args=(parent, interval), name="die-with-parent",
                     daemon=True).start()
    return armed
