"""Never lose or corrupt an output: overwrite refusal, one writer per output, clean signals.

* :func:`claim_output` checks an output path (not a folder when a file is meant, its folder
  exists), refuses to replace existing outputs unless ``force``, and takes an exclusive
  ``flock`` on it for as long as the ``with`` block runs, so a second writer fails at once
  with a message instead of interleaving bytes into the same file.
* :func:`interrupt_signals` turns SIGTERM and SIGHUP into the same :class:`KeyboardInterrupt`
  as Ctrl-C, so every writer's ``finally`` / ``with`` closes its file (CSV flushed, rerun
  footer written) whichever way the process is asked to stop. Only the first signal is raised:
  a second one (``kill`` sent twice) cannot cut that closing short and leave a lock behind.
  :func:`exit_code` is the conventional status of a command ended so: 128 + the signal's
  number (SIGINT 130, SIGTERM 143, SIGHUP 129).
* :func:`remove_stale_empty_lock` clears a pid lock file that names no writer and is old (its
  writer was killed between creating and filling it), which would otherwise refuse forever.
* :func:`claim_output` turns the system's refusal (read-only folder, full disk) into one
  :class:`OutputError` line before any work.
* :class:`Interrupted` is that interrupt with a note of what was kept, raised again by the
  code that knows ("kept 4 grasps in results.csv; demo.rrd finalised").
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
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


def exit_code(exc: BaseException) -> int:
    """The exit status of a command stopped by ``exc``: 128 + its signal's number."""
    try:
        return 128 + int(signal.Signals[signal_name(exc)])
    except KeyError:
        return 128 + int(signal.SIGINT)


#: Set once a stop signal has been raised: later ones are ignored (the stop is under way).
_STOPPING: list[str] = []
_DEPTH = [0]


def _signalled(signum: int) -> KeyboardInterrupt:
    return _Signalled(signal.Signals(signum).name)


@contextlib.contextmanager
def interrupt_signals(signals: Sequence[int] = (signal.SIGTERM, signal.SIGHUP),
                      make: Callable[[int], BaseException] = _signalled) -> Iterator[None]:
    """While active, ``signals`` (SIGTERM and SIGHUP) raise KeyboardInterrupt like SIGINT
    (main thread only); ``make(signum)`` gives another exception to raise instead.

    Only the first stop signal is raised; any later one, here or in a nested block, is
    ignored, so a signal sent twice cannot interrupt the clean-up the first one started.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _DEPTH[0] == 0:
        _STOPPING.clear()

    def handler(signum, _frame):
        if _STOPPING:
            return
        _STOPPING.append(signal.Signals(signum).name)
        raise make(signum)

    old = {}
    _DEPTH[0] += 1
    try:
        for sig in signals:
            old[sig] = signal.signal(sig, handler)
        yield
    finally:
        # a stop signal between the outermost block's end and the handlers' restoring is not
        # raised from here (it would escape whatever clean-up called us): the work is done
        if _DEPTH[0] == 1:
            _STOPPING.append("leaving")
        for sig, h in old.items():
            signal.signal(sig, h)
        _DEPTH[0] -= 1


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
    if _DEPTH[0] == 0:
        _STOPPING.clear()

    def handler(signum, _frame):
        if not late and not _STOPPING:
            name = signal.Signals(signum).name
            _STOPPING.append(name)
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


def cannot_write(path: str | os.PathLike, exc: OSError) -> OutputError:
    """The one-line error for an output the system refuses (read-only folder, no space)."""
    reason = exc.strerror or type(exc).__name__
    return OutputError(f"{path}: cannot write here ({reason}); choose another output")


def _lock(lock_path: Path, target: Path):
    try:
        fh = open(lock_path, "a+")  # noqa: SIM115 - kept open while the lock is held
    except OSError as exc:
        raise cannot_write(target, exc) from None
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


#: A writer fills its lock file at once; an empty one older than this was left by a kill.
STALE_EMPTY_LOCK_S = 10.0


def remove_stale_empty_lock(path: str | os.PathLike, min_age: float = STALE_EMPTY_LOCK_S) -> bool:
    """Remove a lock file that holds no writer's id (empty or unreadable) and is older than
    ``min_age`` seconds: its writer was killed between creating and filling it. True if
    removed; a fresh or filled lock is left alone."""
    path = Path(path)
    try:
        info = path.stat()
        text = path.read_text(errors="replace").strip()
    except OSError:  # gone, or not ours to judge
        return False
    if text and text.split()[0].isdigit():
        return False
    if time.time() - info.st_mtime < min_age:
        return False
    try:
        path.unlink()
    except OSError:
        return False
    return True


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
        try:
            path.mkdir(exist_ok=True)
        except OSError as exc:
            raise cannot_write(path, exc) from None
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
