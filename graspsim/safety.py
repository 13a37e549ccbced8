"""Never lose or corrupt an output: overwrite refusal, one writer per output, clean signals.

* :func:`claim_output` checks an output path (not a folder when a file is meant, its folder
  exists), refuses to replace existing outputs unless ``force``, and takes an exclusive
  ``flock`` on it for as long as the ``with`` block runs, so a second writer fails at once
  with a message instead of interleaving bytes into the same file.
* :func:`interrupt_signals` turns SIGTERM and SIGHUP into the same :class:`KeyboardInterrupt`
  as Ctrl-C, so every writer's ``finally`` / ``with`` closes its file (CSV flushed, rerun
  footer written) whichever way the process is asked to stop.
* :class:`Interrupted` is that interrupt with a note of what was kept, raised again by the
  code that knows ("kept 4 grasps in results.csv; demo.rrd finalised").
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

from graspsim.errors import GraspSimError

LOCK_SUFFIX = ".lock"
FOLDER_LOCK = ".graspsim.lock"


class OutputError(GraspSimError):
    """An output that must not be written: exists, is a folder, has no folder, is locked."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, SIGTERM or SIGHUP, with what was saved before stopping."""

    def __init__(self, kept: str = "", signal_name: str = "") -> None:
        super().__init__(kept)
        self.kept, self.signal_name = kept, signal_name


class _Signalled(KeyboardInterrupt):
    """SIGTERM/SIGHUP delivered as a KeyboardInterrupt (carries the signal's name)."""

    def __init__(self, signal_name: str) -> None:
        super().__init__(signal_name)
        self.signal_name = signal_name


def signal_name(exc: BaseException) -> str:
    """The signal behind an interrupt ("SIGTERM"), "SIGINT" for Ctrl-C."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        name = getattr(exc, "signal_name", "")
        if name:
            return name
        exc = exc.__cause__ or exc.__context__
    return "SIGINT"


def with_kept(exc: KeyboardInterrupt, kept: str) -> Interrupted:
    """An :class:`Interrupted` saying ``kept``, carrying the signal of ``exc``."""
    return Interrupted(kept, signal_name(exc))


@contextlib.contextmanager
def interrupt_signals() -> Iterator[None]:
    """While active, SIGTERM and SIGHUP raise KeyboardInterrupt like SIGINT (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    def handler(signum, _frame):
        raise _Signalled(signal.Signals(signum).name)

    old = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        old[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


@contextlib.contextmanager
def interrupts_deferred() -> Iterator[list[KeyboardInterrupt]]:
    """While active, Ctrl-C, SIGTERM and SIGHUP are noted, not raised (main thread only).

    For closing outputs (a rerun footer, the last results rows): a signal that arrives then
    must not cut the closing short. The yielded list holds the interrupt to raise afterwards.
    """
    late: list[KeyboardInterrupt] = []
    if threading.current_thread() is not threading.main_thread():
        yield late
        return

    def handler(signum, _frame):
        if not late:
            name = signal.Signals(signum).name
            late.append(KeyboardInterrupt() if signum == signal.SIGINT else _Signalled(name))

    old = {}
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        old[sig] = signal.signal(sig, handler)
    try:
        yield late
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def check_output_file(path: str | os.PathLike, force: bool = False, what: str = "output",
                      flag: str = "--force") -> Path:
    """``path`` as a file output: refuse a folder, a missing parent, or an existing file."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{path}: is a folder; give a file name for the {what}")
    if not path.parent.is_dir():
        raise OutputError(f"{path}: folder {path.parent} does not exist")
    if path.exists() and not force:
        raise OutputError(f"{path}: already exists (use {flag} to replace it)")
    return path


def _lock(lock_path: Path, target: Path):
    fh = open(lock_path, "a+")  # noqa: SIM115 - kept open while the lock is held
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.seek(0)
        holder = fh.read().strip() or "?"
        fh.close()
        raise OutputError(f"{target}: another graspsim (pid {holder}) is writing it; wait "
                          "for it to finish or choose another output") from None
    fh.seek(0)
    fh.truncate()
    fh.write(f"{os.getpid()}\n")
    fh.flush()
    return fh


@contextlib.contextmanager
def claim_output(path: str | os.PathLike, force: bool = False, folder: bool = False,
                 outputs: Sequence[str] | None = (), append: bool = False) -> Iterator[Path]:
    """Hold an exclusive lock on an output file or folder while writing it.

    A file: refused when it is a folder, its folder is missing, or it exists (unless
    ``force`` or ``append``); locked through ``PATH.lock``. A folder (``folder=True``):
    created if missing; refused when any of ``outputs`` already exists in it, or with
    ``outputs=None`` when it holds anything (unless ``force``); locked through
    ``DIR/.graspsim.lock``. The lock file is removed at the end.
    """
    path = Path(path)
    if folder:
        if path.exists() and not path.is_dir():
            raise OutputError(f"{path}: is a file; give a folder for the outputs")
        if not path.parent.is_dir():
            raise OutputError(f"{path}: folder {path.parent} does not exist")
        path.mkdir(exist_ok=True)
        lock_path = path / FOLDER_LOCK
    else:
        check_output_file(path, force=True)
        lock_path = path.with_name(path.name + LOCK_SUFFIX)
    fh = _lock(lock_path, path)
    try:
        if folder:
            names = outputs if outputs is not None else sorted(
                p.name for p in path.iterdir() if p.name != FOLDER_LOCK)
            existing = [n for n in names if (path / n).exists()]
            if existing and not force:
                raise OutputError(f"{path / existing[0]}: already exists (use --force to "
                                  "replace the outputs in this folder)")
        elif path.exists() and not (force or append):
            raise OutputError(f"{path}: already exists (use --force to replace it)")
        yield path
    finally:
        with contextlib.suppress(OSError):
            lock_path.unlink()
        fh.close()


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` to write; renamed onto ``path`` only when complete.

    The temporary file keeps the suffix (``np.savez`` adds none), is fsynced, then moved with
    ``os.replace``: a crash or error mid-write leaves the old file (or none), never a partial
    one under the final name. The temporary file is removed on failure.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}-{threading.get_ident()}"
                         f"{path.suffix}")
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    with contextlib.suppress(OSError):  # the rename itself survives a power cut
        fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
