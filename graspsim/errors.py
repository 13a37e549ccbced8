"""The exception hierarchy: every error graspsim raises for bad input derives from GraspSimError.

The CLI turns a ``GraspSimError`` into one line on stderr and exit code 2.
Messages name the source (file, port), the place (line, field, byte offset) and what was expected.
"""

from __future__ import annotations


class GraspSimError(Exception):
    """Root of all graspsim errors."""


class SpecError(GraspSimError):
    """A data file (hand, object, column map, layout, calibration, manifest) is malformed."""

    def __init__(self, source: object, field: str | None, message: str):
        self.source = str(source)
        self.field = field
        where = f"{self.source}: {field}" if field else self.source
        super().__init__(f"{where}: {message}")


class UnknownNameError(GraspSimError, KeyError):
    """A hand, object, classifier or grasp type name that does not exist."""

    def __init__(self, kind: str, name: str, known: list[str] | tuple[str, ...]):
        self.kind, self.name, self.known = kind, name, list(known)
        listed = ", ".join(sorted(self.known)) or "none"
        super().__init__(f"unknown {kind} {name!r} (known: {listed})")

    def __str__(self) -> str:  # KeyError would quote the message
        return self.args[0]


class RecordingError(GraspSimError):
    """A glove recording cannot be read (names file and line)."""


class GloveError(GraspSimError):
    """The glove or its serial line misbehaved."""


class GloveTimeoutError(GloveError):
    """No data arrived from the glove within the timeout."""


class GloveDisconnectedError(GloveError):
    """The serial port went away (cable pulled, device closed)."""


class SimulationError(GraspSimError):
    """Physics went wrong."""


class DivergenceError(SimulationError):
    """The simulation diverged: NaN, runaway velocity, or an object fell through the table."""


class ModelStoreError(GraspSimError):
    """A stored classifier is malformed, tampered with, or incompatible."""


class MissingExtraError(GraspSimError, ImportError):
    """An optional dependency is not installed; the message names the extra to install."""
