"""Addresses of numbers inside a hand.yaml: ``fingers[index].joints[index.distal].origin.xyz[2]``.

A path is field names joined by ``.`` with list selectors in brackets: ``[2]`` is a list
position, ``[index]`` the item of a list of mappings whose ``name`` is ``index`` (fingers,
joints). Joint names hold dots, so they always go in brackets. A path must end on a number.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: One token: a field name, or a bracketed selector.
_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[([^\[\]]+)\]")


class PathError(ValueError):
    """A path that does not parse or does not lead to a number (the caller names the file)."""


@dataclass(frozen=True)
class Step:
    """One step of a path: a mapping key, a list position or a list item by name."""

    kind: str  # "key" | "index" | "name"
    value: str | int

    def text(self) -> str:
        """The step as written in a path."""
        return self.value if self.kind == "key" else f"[{self.value}]"


def parse_path(path: str) -> tuple[Step, ...]:
    """The steps of a path string; raises PathError on bad syntax."""
    if not isinstance(path, str) or not path.strip():
        raise PathError("expected a path such as fingers[index].joints[index.distal].origin.xyz[2]")
    steps, pos, text = [], 0, path.strip()
    while pos < len(text):
        dot = text[pos] == "."
        pos += dot
        m = _TOKEN.match(text, pos)
        if m is None or (dot and not steps):
            raise PathError(f"cannot read {path!r} at character {pos + 1} ({text[pos:]!r})")
        if m.group(1) is not None:
            if steps and not dot:
                raise PathError(f"{path!r}: expected '.' before {m.group(1)!r}")
            steps.append(Step("key", m.group(1)))
        else:
            if dot:
                raise PathError(f"{path!r}: no '.' goes before '[' (at character {pos})")
            sel = m.group(2).strip()
            steps.append(Step("index", int(sel)) if re.fullmatch(r"-?\d+", sel)
                         else Step("name", sel))
        pos = m.end()
    if not steps or steps[0].kind != "key":
        raise PathError(f"{path!r}: must start with a field name")
    return tuple(steps)


def _walk(data, steps: tuple[Step, ...], path: str):
    """The container holding the last step and that step's key (list index or mapping key)."""
    node = data
    for k, step in enumerate(steps):
        done = "".join(("." if s.kind == "key" and j else "") + s.text()
                       for j, s in enumerate(steps[:k]))
        if step.kind == "key":
            if not isinstance(node, dict) or step.value not in node:
                known = ", ".join(sorted(map(str, node))) if isinstance(node, dict) else ""
                raise PathError(f"{path!r}: no field {step.value!r} after {done or 'the top'!r}"
                                + (f" (fields there: {known})" if known else ""))
            key = step.value
        elif not isinstance(node, list):
            raise PathError(f"{path!r}: {done!r} is not a list")
        elif step.kind == "index":
            if not -len(node) <= step.value < len(node):
                raise PathError(f"{path!r}: {done!r} has {len(node)} items, no [{step.value}]")
            key = step.value
        else:
            names = [item.get("name") for item in node if isinstance(item, dict)]
            if step.value not in names:
                raise PathError(f"{path!r}: no item named {step.value!r} in {done!r} "
                                f"(names: {', '.join(map(str, names))})")
            key = names.index(step.value)
        if k == len(steps) - 1:
            return node, key
        node = node[key]
    raise AssertionError("unreachable")


def get_number(data: dict, path: str) -> float:
    """The number at ``path`` in a hand.yaml mapping; raises PathError."""
    node, key = _walk(data, parse_path(path), path)
    value = node[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = {dict: "a mapping", list: "a list"}.get(type(value), repr(value))
        raise PathError(f"{path!r}: leads to {kind}, not a number")
    return float(value)


def set_number(data: dict, path: str, value: float) -> None:
    """Write ``value`` at ``path`` (which must already hold a number) in place."""
    get_number(data, path)
    node, key = _walk(data, parse_path(path), path)
    node[key] = float(value)
