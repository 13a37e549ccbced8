"""Reading the YAML data files (hands, objects, layouts, column maps, calibrations).

One reader, so every file's errors look alike: ``FILE: line L, column C: YAML syntax
error: …`` for bad syntax, and the file named when it cannot be read or is not a mapping.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

from graspsim.errors import SpecError


def read_yaml_mapping(path: str | os.PathLike, what: str = "file") -> dict:
    """Parse a YAML file whose top level must be a mapping; SpecError names file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SpecError(path, None, f"cannot read {what}: {exc.strerror or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SpecError(path, where, f"YAML syntax error: {problem}") from None
    if not isinstance(data, dict):
        raise SpecError(path, None, f"expected a YAML mapping at the top level of this {what}")
    return data
