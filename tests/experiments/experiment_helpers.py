"""Helpers of the experiments tests: tiny specs, run-independent columns."""

from __future__ import annotations

from pathlib import Path

import yaml

#: columns that legitimately differ between two runs of the same trials
VOLATILE = ("wall_time_s", "experiment", "spec_hash", "experiment_hash")


def write_spec(folder: Path, name: str = "tiny", **fields) -> Path:
    """An experiment file: bh3 on can_66, cylindrical, 2 seeds unless overridden."""
    data = {"name": name, "hands": ["bh3"], "objects": ["can_66"],
            "grasp_types": ["cylindrical"], "seeds": 2, **fields}
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def stable(frame):
    """Rows without the columns that vary between runs, sorted by key."""
    return (frame.drop(columns=[c for c in VOLATILE if c in frame])
            .sort_values("key").reset_index(drop=True))


#: ``python -c`` code running the CLI with one method held after N calls (``GRASPSIM_TEST_HOLD``
#: = ``module:Class.method:N``; by default the results store's commit): at the start of the
#: next call (the N parts on disk and counted) a line "held after N calls" is flushed on
#: stdout and the process waits, in a sleep a signal interrupts, until the test signals or
#: kills it. A test synchronised on that line cannot race the run's end: the run has exactly
#: N parts (or planned cases) when the signal lands, however loaded the machine is.
HELD = """
import importlib, os, sys, time
{prelude}
_module, _attr, _after = os.environ["GRASPSIM_TEST_HOLD"].split(":")
_owner, _name = _attr.split(".")
_cls = getattr(importlib.import_module(_module), _owner)
_real, _calls = getattr(_cls, _name), [0]
def _held(self, *args, **kwargs):
    if _calls[0] == int(_after):
        print(f"held after {{_after}} calls", flush=True)
        while True:
            time.sleep(0.05)
    _calls[0] += 1
    return _real(self, *args, **kwargs)
setattr(_cls, _name, _held)
from graspsim.cli import main
sys.exit(main(sys.argv[1:]))
"""
COMMIT = "graspsim.experiments.store:ResultsStore.commit"


def start_held(spec: Path, out: Path, after: int, jobs: int = 1, prelude: str = "",
               where: str = COMMIT):
    """``experiment run`` in its own session, held after ``after`` calls of ``where``
    (``module:Class.method``; a method the pool's workers run is held in each worker)."""
    import os
    import subprocess
    import sys

    cmd = [sys.executable, "-c", HELD.format(prelude=prelude), "experiment", "run", str(spec),
           "-o", str(out), "--jobs", str(jobs), "--chunk", "1", "--quiet"]
    env = {**os.environ, "GRASPSIM_TEST_HOLD": f"{where}:{after}"}
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env)


def wait_held(proc) -> None:
    """Block until the held run says it is held (pytest's timeout guards a hang); fail with
    its stderr if it ended first."""
    line = proc.stdout.readline()
    if not line.startswith("held after"):
        _, err = proc.communicate()
        raise AssertionError(f"the run ended (rc {proc.returncode}) before it was held: "
                             f"{line}{err}")
