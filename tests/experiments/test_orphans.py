"""Workers die with their parent: die_with_parent in a forked child outlives no kill -9."""

import os
import signal
import sys
import time

import pytest
from store_helpers import alive

from graspsim.experiments.orphans import die_with_parent

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")


def _orphan(**kw) -> tuple[int, int]:
    """Fork a parent that forks a worker calling die_with_parent(**kw); kill -9 the parent.

    Returns (worker pid, whether it was armed by prctl).
    """
    read, write = os.pipe()
    parent = os.fork()
    if parent == 0:  # the parent: fork the worker, then wait to be killed
        os.close(read)
        worker = os.fork()
        if worker == 0:
            armed = die_with_parent(**kw)
            os.write(write, f"{os.getpid()} {int(armed)}\n".encode())
            time.sleep(120)
            os._exit(0)
        time.sleep(120)
        os._exit(0)
    os.close(write)
    with os.fdopen(read) as f:
        pid, armed = map(int, f.readline().split())
    os.kill(parent, signal.SIGKILL)
    os.waitpid(parent, 0)
    return pid, armed


def _gone_within(pid: int, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not alive(pid):
            return True
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)  # do not leave it behind when the test fails
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl is Linux-only")
def test_prctl_kills_the_worker_when_its_parent_is_killed():
    pid, armed = _orphan(interval=3600.0)  # the watchdog would take an hour: prctl acts
    assert armed == 1
    assert _gone_within(pid, 60.0)  # a hang guard: it goes at once, a loaded machine is slow


def test_the_watchdog_alone_ends_the_worker():
    pid, armed = _orphan(interval=0.1, use_prctl=False)
    assert armed == 0
    assert _gone_within(pid, 60.0)  # a hang guard: it goes at once, a loaded machine is slow


def test_a_worker_with_a_live_parent_keeps_running():
    worker = os.fork()
    if worker == 0:
        die_with_parent(interval=0.05)
        time.sleep(1.0)
        os._exit(7)
    _, status = os.waitpid(worker, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 7
