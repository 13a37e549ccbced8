"""Find graspsim's data directories (models, objects, classifiers, recordings).

From a source checkout they are the top-level folders next to the package; from an
installed wheel they live in ``graspsim/data/``. ``GRASPSIM_DATA`` overrides both.
"""

from __future__ import annotations

import os
from pathlib import Path

from graspsim.errors import UnknownNameError

DATA_KINDS = ("models", "objects", "classifiers", "recordings")
#: What one entry of each data directory is called in messages.
_ENTRY = {"models": "hand", "objects": "object", "classifiers": "classifier",
          "recordings": "recording"}
_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(kind: str) -> Path:
    """Return the directory holding one kind of shipped data."""
    if kind not in DATA_KINDS:
        raise UnknownNameError("data kind", kind, DATA_KINDS)
    override = os.environ.get("GRASPSIM_DATA")
    candidates = [Path(override) / kind] if override else []
    candidates += [_PACKAGE_DIR / "data" / kind, _PACKAGE_DIR.parent / kind]
    for candidate in candidates:
        if candidate.is_dir():
            return candidate
    return candidates[-1]


def list_names(kind: str, marker: str) -> list[str]:
    """Names of the sub-folders of a data directory that contain ``marker`` (e.g. hand.yaml)."""
    root = data_dir(kind)
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / marker).is_file())


def resolve(kind: str, name_or_path: str | os.PathLike, marker: str) -> Path:
    """Turn a shipped name or a path (folder or file) into the path of its ``marker`` file.

    A folder holding ``marker`` is used as given. Otherwise a bare name (no path separator)
    is a shipped name first, so a stray file called ``default`` or ``can_66`` in the working
    directory never shadows the shipped one; anything else is a path to the file itself.
    """
    path = Path(name_or_path)
    if path.is_dir() and (path / marker).is_file():
        return path / marker
    text = str(name_or_path)
    bare = os.sep not in text and not (os.altsep and os.altsep in text)
    candidate = data_dir(kind) / text / marker
    if bare and candidate.is_file():
        return candidate
    if path.is_file():
        return path
    raise UnknownNameError(_ENTRY.get(kind, kind), str(name_or_path), list_names(kind, marker))
