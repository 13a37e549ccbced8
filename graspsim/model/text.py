"""Deterministic number text for generated files (URDF, OBJ): one formatter, any precision."""

from __future__ import annotations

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
