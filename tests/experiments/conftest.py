"""Tiny experiments for the experiments tests (physics sweeps belong in bench/)."""

import pytest
from experiment_helpers import write_spec


@pytest.fixture
def spec_file(tmp_path):
    """Write a tiny experiment file (bh3, can_66, cylindrical, 2 seeds unless overridden)."""
    return lambda **fields: write_spec(tmp_path, **fields)
