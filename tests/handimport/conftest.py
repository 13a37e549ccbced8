"""Fixture hand URDFs for the `hands import` tests, written once per session."""

from __future__ import annotations

import pytest
from fixture_hands import DESIGNS, write_fixture


@pytest.fixture(scope="session")
def fixture_urdfs(tmp_path_factory) -> dict:
    """name -> URDF path of each generated fixture hand (claw3, quad4, penta5)."""
    root = tmp_path_factory.mktemp("fixture_hands")
    return {name: write_fixture(name, root) for name in DESIGNS}
