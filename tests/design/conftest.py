"""Fixtures of the design tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from design_helpers import write_spec


@pytest.fixture
def tiny_spec(tmp_path: Path) -> Path:
    """The tiny spec as a file."""
    return write_spec(tmp_path)
