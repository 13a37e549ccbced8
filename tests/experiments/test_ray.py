"""The Ray backend gives the pool's results row for row (skipped, not faked, without ray)."""

import importlib.util
import os
import sys

import pandas as pd
import pytest
from experiment_helpers import stable

from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import load_experiment
from graspsim.experiments.store import read_results

pytestmark = pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                                reason="ray is not installed (pip install 'graspsim[ray]')")


def test_ray_matches_the_local_pool(spec_file, tmp_path):
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")  # before ray is imported
    spec = load_experiment(spec_file(hands=["bh3", "sah"], seeds=1))
    run_experiment(spec, tmp_path / "pool", jobs=2, quiet=True)
    summary = run_experiment(spec, tmp_path / "ray", jobs=2, backend="ray", quiet=True,
                             chunk_size=1)
    assert summary.ran == 2 and summary.failed == 0
    assert not sys.modules["ray"].is_initialized()  # the executor shut down the Ray it started
    pd.testing.assert_frame_equal(stable(read_results(tmp_path / "pool")),
                                  stable(read_results(tmp_path / "ray")))
