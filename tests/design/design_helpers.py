"""The tiny design spec of the design tests, and a writer for variants of it."""

from __future__ import annotations

from pathlib import Path

TINY = """\
name: tiny
base: bh3
parameters:
  spread:
    scale: true
    range: [0.8, 1.2]
    paths:
      - fingers[index].joints[index.lateral].origin.xyz[1]
      - fingers[middle].joints[middle.lateral].origin.xyz[1]
  thumb_pitch: {path: "fingers[thumb].joints[thumb.lateral].origin.rpy[1]", range: [-70, -50]}
objective:
  objects: [can_66]
  grasp_types: [cylindrical]
  seeds: 1
  search: {budget: 24, population: 12, top_k: 1, seeds: 1}
optimiser: {sampler: tpe, seed: 3, designs: 3, startup: 2, prune_after: 0}
"""


def write_spec(folder: Path, text: str = TINY, name: str = "tiny.yaml") -> Path:
    """Write a design spec into ``folder``; returns its path."""
    path = folder / name
    path.write_text(text)
    return path
