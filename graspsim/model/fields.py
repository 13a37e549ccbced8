"""Reading the YAML data files (hands, objects, layouts, column maps, calibrations).

One reader, so every file's errors look alike: ``FILE: line L, column C: YAML syntax
error: …`` for bad syntax, and the file named when it cannot be read or is not a mapping;
:class:`FieldReader` then reads typed fields and names the dotted field path on a mistake.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import yaml

from graspsim.errors import SpecError


class NumberLoader(yaml.SafeLoader):
    """yaml's safe loader, reading ``1e6`` and ``1e-9`` as numbers (YAML 1.2), not strings."""


_FLOAT = "tag:yaml.org,2002:float"
NumberLoader.yaml_implicit_resolvers = {
    first: [r for r in resolvers if r[0] != _FLOAT]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
NumberLoader.add_implicit_resolver(_FLOAT, re.compile(r"""^(?:
     [-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X), list("-+0123456789."))


def load_yaml_text(text: str):
    """``yaml.safe_load`` with YAML 1.2 numbers (``1e6`` is a float)."""
    return yaml.load(text, Loader=NumberLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml_mapping(path: str | os.PathLike, what: str = "file") -> dict:
    """Parse a YAML file whose top level must be a mapping; SpecError names file and line."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SpecError(path, None, f"cannot read {what}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")  # a BOM (Excel, Notepad) is fine
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SpecError(path, f"line {line}, byte {exc.start}",
                        f"not UTF-8 text (byte 0x{raw[exc.start]:02x})") from None
    try:
        data = load_yaml_text(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SpecError(path, where, f"YAML syntax error: {problem}") from None
    if not isinstance(data, dict):
        raise SpecError(path, None, f"expected a YAML mapping at the top level of this {what}")
    return data


_MISSING = object()


class FieldReader:
    """Typed access to a YAML mapping that reports errors as file + dotted field."""

    def __init__(self, source: str | os.PathLike, angle_scale: float = 1.0):
        self.source = source
        self.angle_scale = angle_scale

    def fail(self, where: str, message: str) -> SpecError:
        """A SpecError naming this file and the dotted field ``where``."""
        return SpecError(self.source, where, message)

    def get(self, data: dict, key: str, where: str, default=_MISSING):
        """``data[key]`` (``default`` when absent; required when no default is given)."""
        if not isinstance(data, dict):
            raise self.fail(where, f"expected a mapping, got {type(data).__name__}")
        if key not in data:
            if default is _MISSING:
                raise self.fail(f"{where}.{key}" if where else key, "missing required field")
            return default
        return data[key]

    def number(self, value, where: str, positive: bool = False, nonneg: bool = False) -> float:
        """A finite number (optionally > 0 or >= 0)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(where, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(where, f"must be > 0, got {value!r}")
        if nonneg and value < 0:
            raise self.fail(where, f"must be >= 0, got {value!r}")
        return value

    def vector(self, value, where: str, n: int = 3) -> tuple[float, ...]:
        """A list of exactly ``n`` finite numbers."""
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise self.fail(where, f"expected a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{where}[{i}]") for i, v in enumerate(value))

    def angle(self, value, where: str) -> float:
        """An angle in the file's units, returned in radians."""
        return self.number(value, where) * self.angle_scale

    def angles(self, value, where: str, n: int = 3) -> tuple[float, ...]:
        """``n`` angles in the file's units, returned in radians."""
        return tuple(v * self.angle_scale for v in self.vector(value, where, n))

    def name(self, value, where: str) -> str:
        """A non-empty name."""
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where, f"expected a non-empty name, got {value!r}")
        return value

    def origin(self, data: dict, where: str) -> tuple[tuple, tuple]:
        """The optional ``origin: {xyz, rpy}`` of an element (rpy in the file's units)."""
        origin = self.get(data, "origin", where, {}) or {}
        if not isinstance(origin, dict):
            raise self.fail(f"{where}.origin", "expected a mapping with xyz and rpy")
        xyz = self.vector(origin.get("xyz", [0, 0, 0]), f"{where}.origin.xyz")
        rpy = self.angles(origin.get("rpy", [0, 0, 0]), f"{where}.origin.rpy")
        return xyz, rpy
