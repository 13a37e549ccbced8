"""Find graspsim's data: the shipped directories and the user's search path.

Shipped data (models, objects, classifiers, recordings): from a source checkout the
top-level folders next to the package; from an installed wheel ``graspsim/data/``;
``GRASPSIM_DATA`` overrides both. Names (``load_hand("myhand")``) are looked up on a search
path, first match wins: each folder of ``GRASPSIM_PATH`` (``os.pathsep``-separated; each
holds ``models/``, ``objects/``, ...), then ``./models``, ``./objects``, ... of the current
folder, then the shipped directory. User files never go into the installed package.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from graspsim.errors import UnknownNameError

DATA_KINDS = ("models", "objects", "classifiers", "recordings", "experiments", "designs")
#: What one entry of each data directory is called in messages.
_ENTRY = {"models": "hand", "objects": "object", "classifiers": "classifier",
          "recordings": "recording", "experiments": "experiment",
          "designs": "design spec"}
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


def _spec_file(kind: str, path: str | os.PathLike) -> Path:
    source = Path(path)
    if not source.exists() and "/" not in str(path) and not source.suffix:
        shipped = data_dir(kind) / f"{path}.yaml"
        if shipped.is_file():
            source = shipped
    return source.resolve()


def experiment_file(path: str | os.PathLike) -> Path:
    """``path`` resolved, or the shipped ``experiments/NAME.yaml`` a bare name stands for."""
    return _spec_file("experiments", path)


def design_file(path: str | os.PathLike) -> Path:
    """``path`` resolved, or the shipped ``designs/NAME.yaml`` a bare name stands for."""
    return _spec_file("designs", path)


def search_path(kind: str) -> list[tuple[str, Path]]:
    """Where names of one kind are looked up, in order: (origin, folder) pairs.

    Origins: ``GRASPSIM_PATH``, ``./`` (the current folder) and ``shipped``; a folder that
    appears twice (a checkout's ``./models`` is the shipped one) is listed once.
    """
    shipped = data_dir(kind)
    entries = [("GRASPSIM_PATH", Path(p) / kind)
               for p in os.environ.get("GRASPSIM_PATH", "").split(os.pathsep) if p]
    entries += [("./", Path.cwd() / kind), ("shipped", shipped)]
    seen, out = set(), []
    for origin, folder in entries:
        key = folder.resolve() if folder.exists() else folder.absolute()
        if key in seen:
            continue
        seen.add(key)
        out.append(("shipped" if key == shipped.resolve() else origin, folder))
    return out


def find_all(kind: str, marker: str) -> dict[str, Path]:
    """Every name found on the search path -> its ``marker`` file (first match wins)."""
    found: dict[str, Path] = {}
    for _, folder in search_path(kind):
        if not folder.is_dir():
            continue
        for p in sorted(folder.iterdir()):
            if (p / marker).is_file():
                found.setdefault(p.name, p / marker)
    return found


def _on_search_path(kind: str, name: str, marker: str) -> tuple[str, Path] | None:
    """(origin, marker path) of the first folder called ``name`` on the search path."""
    for origin, folder in search_path(kind):
        candidate = folder / name / marker
        if candidate.is_file():
            return origin, candidate
    return None


_NOTED: set[str] = set()


def _note(text: str) -> None:
    """One line on stderr, once per process (a name is resolved many times in a run)."""
    if text not in _NOTED:
        _NOTED.add(text)
        print(f"note: {text}", file=sys.stderr)


def list_names(kind: str, marker: str) -> list[str]:
    """Names of the folders holding ``marker`` (e.g. hand.yaml) on the kind's search path."""
    return sorted(find_all(kind, marker))


def resolve(kind: str, name_or_path: str | os.PathLike, marker: str) -> Path:
    """Turn a name (looked up on the search path) or a path into the path of its ``marker``.

    A folder holding ``marker`` is used as given. Otherwise a bare name (no path separator) is
    looked up on the search path first, so a stray file called ``default`` or ``can_66`` in the
    working directory never shadows a known one; anything else is a path to the file itself.
    When a bare name could mean both, a one-line note on stderr says which was used.
    """
    path = Path(name_or_path)
    text = str(name_or_path)
    bare = os.sep not in text and not (os.altsep and os.altsep in text)
    if path.is_dir() and (path / marker).is_file():
        if bare:
            known = _on_search_path(kind, text, marker)
            if known is not None and known[1].resolve() != (path / marker).resolve():
                _note(f"using ./{text} (a folder with {marker}), not the {known[0]} "
                      f"{_ENTRY.get(kind, kind)} '{text}'")
        return path / marker
    if bare:
        known = _on_search_path(kind, text, marker)
        if known is not None:
            if path.exists():
                what = "folder" if path.is_dir() else "file"
                _note(f"using {known[0]} {_ENTRY.get(kind, kind)} '{text}' (a {what} ./{text} "
                      f"exists; pass ./{text} to use it)")
            return known[1]
    if path.is_file():
        return path
    raise UnknownNameError(_ENTRY.get(kind, kind), str(name_or_path), list_names(kind, marker))
