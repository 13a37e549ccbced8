"""Helpers of the store tests: a hand folder to edit, parts to spoil, one-line refusals."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from graspsim.assets import data_dir
from graspsim.cli import main


def hand_copy(folder: Path, name: str = "bh3") -> Path:
    """A copy of the shipped hand folder ``name`` (its plans too), to edit."""
    target = folder / f"{name}_copy"
    shutil.copytree(data_dir("models") / name, target)
    (target / "hand.urdf").unlink(missing_ok=True)  # written again from hand.yaml on load
    return target


def weaken(hand: Path, divisor: float = 1500.0) -> None:
    """Divide every joint effort of a hand.yaml (its grasps then slip)."""
    path = hand / "hand.yaml"
    text = re.sub(r"(\beffort: )([0-9.eE+-]+)",
                  lambda m: f"{m.group(1)}{float(m.group(2)) / divisor:g}", path.read_text())
    path.write_text(text)


def parts(out: Path) -> list[Path]:
    """The committed parts of a results folder."""
    return sorted(out.glob("part-*.parquet"))


def refusal(capsys, argv: list[str]) -> str:
    """Run the CLI, expect exit 2 and one line on stderr (no traceback); returns the line."""
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def alive(pid: int) -> bool:
    """Whether a process runs (a zombie waiting for init to reap it does not count)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except FileNotFoundError:
        return False
