"""Deterministic number text for generated files (URDF, OBJ): one formatter, any precision."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable


def fmt(x: float, digits: int = 10) -> str:
    """Fixed float text: ``digits`` significant digits, noise below 1e-12 and -0 written as 0."""
    x = float(x)
    if abs(x) < 1e-12:
        return "0"
    text = format(x, f".{digits}g")
    return "0" if text == "-0" else text


def vec(values: Iterable[float], digits: int = 10) -> str:
    """Space-separated fixed float text of a vector."""
    return " ".join(fmt(v, digits) for v in values)


def finite_for_json(obj):
    """``obj`` with every NaN or infinity (float or numpy) replaced by None, recursively."""
    if isinstance(obj, float) or type(obj).__name__ in ("float32", "float64", "float16"):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_for_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_for_json(v) for v in obj]
    return obj


def json_text(obj, **kwargs) -> str:
    """``json.dumps`` that never writes NaN or Infinity (invalid JSON): they become null."""
    return json.dumps(finite_for_json(obj), allow_nan=False, **kwargs)
