"""Part files of a results folder: written atomically, read with checks, told apart.

A part carries, in its Parquet metadata and in every row, the ``experiment_hash`` of the
experiment that wrote it. Reading a part says in one line what is wrong with it: not
Parquet (truncated, 0 bytes, another format: :class:`CorruptPart`), or not of this
experiment (another experiment hash or other columns: :class:`ForeignPart`).
"""

from __future__ import annotations

import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from graspsim.errors import GraspSimError

#: Parquet metadata keys of a part.
META_EXPERIMENT = b"graspsim.experiment_hash"
META_SPEC = b"graspsim.spec_hash"
#: What a corrupt part is renamed to: pyarrow and pandas skip names starting with ``_``.
CORRUPT_PREFIX = "_"
CORRUPT_SUFFIX = ".corrupt"


class CorruptPart(GraspSimError):
    """A part file that is not readable Parquet (truncated, empty, another format)."""

    def __init__(self, path: Path, why: str):
        self.path = path
        super().__init__(f"{path}: not a readable Parquet part ({why})")


class ForeignPart(GraspSimError):
    """A readable part that another experiment (or another program) wrote."""

    def __init__(self, path: Path, why: str, advice: str | None = None):
        self.path = path
        super().__init__(f"{path}: {why}; {advice or f'move it out of {path.parent}'}")


def read_part(path: Path) -> pa.Table:
    """A part's table; CorruptPart when it is not readable Parquet."""
    try:
        if path.stat().st_size == 0:
            raise CorruptPart(path, "0 bytes")
        return pq.read_table(path)
    except CorruptPart:
        raise
    except (OSError, pa.ArrowException) as exc:
        why = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise CorruptPart(path, why) from None


def part_identity(table: pa.Table) -> str | None:
    """The experiment hash a part was written with (metadata, else its rows), or None."""
    meta = table.schema.metadata or {}
    if META_EXPERIMENT in meta:
        return meta[META_EXPERIMENT].decode()
    if "experiment_hash" in table.column_names:
        values = set(table.column("experiment_hash").to_pylist())
        if len(values) == 1:
            return values.pop()
    return None


def check_part(path: Path, table: pa.Table, schema: pa.Schema, experiment: str | None,
               spec_hash: str | None = None) -> None:
    """Raise ForeignPart unless the part has this schema and this experiment's hash.

    ``experiment`` None (a folder written before experiment hashes): every row's spec_hash
    must be ``spec_hash``.
    """
    names = table.column_names
    if names != schema.names:
        missing = [n for n in schema.names if n not in names]
        extra = [n for n in names if n not in schema.names]
        what = (f"no column {missing[0]!r}" if missing else
                f"an unknown column {extra[0]!r}" if extra else "its columns in another order")
        raise ForeignPart(path, f"not a part of this results folder ({what})")
    if experiment is None:
        hashes = set(table.column("spec_hash").to_pylist()) - {spec_hash}
        if hashes:
            raise ForeignPart(path, f"written by another experiment (spec hash "
                                    f"{sorted(map(str, hashes))[0]}, this folder's {spec_hash})")
        return
    found = part_identity(table)
    rows = set(table.column("experiment_hash").to_pylist())
    if found != experiment or rows != {experiment}:
        other = found if found != experiment else sorted(map(str, rows - {experiment}))[0]
        raise ForeignPart(path, f"written by another experiment (experiment hash {other}, "
                                f"this folder's {experiment})")


def write_part(path: Path, table: pa.Table, metadata: dict[bytes, bytes]) -> Path:
    """Write a part atomically (hidden temporary file, fsync, rename, fsync the folder)."""
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **metadata})
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp)
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)
    fsync_dir(path.parent)
    return path


def move_aside(path: Path) -> Path:
    """Rename a corrupt part so no reader takes it for data; returns the new path."""
    target = path.with_name(f"{CORRUPT_PREFIX}{path.name}{CORRUPT_SUFFIX}")
    n = 1
    while target.exists():
        target = path.with_name(f"{CORRUPT_PREFIX}{path.name}.{n}{CORRUPT_SUFFIX}")
        n += 1
    os.replace(path, target)
    fsync_dir(path.parent)
    return target


def fsync_dir(path: Path) -> None:
    """Make a rename in ``path`` durable."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
