"""Helpers of the experiments tests: tiny specs, run-independent columns."""

from __future__ import annotations

from pathlib import Path

import yaml

#: columns that legitimately differ between two runs of the same trials
VOLATILE = ("wall_time_s", "experiment", "spec_hash", "experiment_hash")


def write_spec(folder: Path, name: str = "tiny", **fields) -> Path:
    """An experiment file: bh3 on can_66, cylindrical, 2 seeds unless overridden."""
    data = {"name": name, "hands": ["bh3"], "objects": ["can_66"],
            "grasp_types": ["cylindrical"], "seeds": 2, **fields}
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def stable(frame):
    """Rows without the columns that vary between runs, sorted by key."""
    return (frame.drop(columns=[c for c in VOLATILE if c in frame])
            .sort_values("key").reset_index(drop=True))
