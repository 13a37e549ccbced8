"""Labelled grasp feature sets from recordings on disk (any layout, any class names).

Labels come from, in order: a sidecar CSV (``file,label``), the recording's per-frame
``label`` column, its ``grasp_type`` / ``label`` metadata, or the folder it sits in
(``DATA/<label>/*.txt``, one grasp per file). Subjects come from ``meta["subject"]`` or the
folder name.
"""

from __future__ import annotations

import csv
import hashlib
import os
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from graspsim.classify.features import (
    FeatureSpec,
    feature_vector,
    recording_angles,
)
from graspsim.classify.segmentation import (
    end_windows,
    find_segments,
    peak_segment,
    rest_posture,
    segment_by_phases,
    steady_segment,
    whole_segment,
)
from graspsim.errors import GraspSimError, RecordingError, SpecError
from graspsim.glove.calibration import Calibration
from graspsim.glove.loading import find_calibration
from graspsim.glove.rate import sample_rate
from graspsim.types import Recording

RECORDING_SUFFIXES = (".csv", ".npz", ".txt", ".tsv", ".dat", ".log")
NON_GRASP_LABELS = ("", "rest", "unknown", "none", "-")


@dataclass(frozen=True)
class Dataset:
    """Feature matrix ``X`` (n, d), labels ``y``, subjects ``groups`` and where each came from."""

    X: np.ndarray
    y: np.ndarray
    groups: np.ndarray
    sources: tuple[str, ...]
    file_sha256: dict
    units: str
    spec: FeatureSpec
    notes: tuple[SegmentNote, ...] = ()

    def sha256(self) -> str:
        """Hash of the training data: each file's content hash with its labels, in order."""
        h = hashlib.sha256()
        for src, label in zip(self.sources, self.y, strict=True):
            h.update(f"{self.file_sha256[src]}:{label}\n".encode())
        return h.hexdigest()

    def summary(self) -> dict:
        """Counts per class and subject, for the manifest."""
        return {
            "sha256": self.sha256(),
            "n_samples": int(len(self.y)),
            "n_files": len(self.file_sha256),
            "per_class": {str(k): int(v) for k, v in sorted(Counter(self.y).items())},
            "subjects": sorted({str(g) for g in self.groups}),
            "units": self.units,
        }


def read_recording(path, column_map=None, allow_out_of_range: bool = False):
    """graspsim.glove.read_recording (any supported file, optional column map)."""
    try:
        from graspsim.glove import read_recording as read
    except ImportError:  # the glove package's re-export is optional; the reader is not
        from graspsim.glove.recording_io import read_recording as read
    return read(path, column_map=column_map, allow_out_of_range=allow_out_of_range)


def list_recordings(paths, exclude=()) -> list[tuple[Path, Path]]:
    """(file, root it was found under) for every recording file under the given paths."""
    excluded = {Path(p).resolve() for p in exclude}
    found = []
    for p in paths:
        p = Path(p)
        if p.is_file():
            found.append((p, p.parent))
        elif p.is_dir():
            for f in sorted(p.rglob("*")):
                if (
                    f.is_file()
                    and f.suffix.lower() in RECORDING_SUFFIXES
                    and not f.name.startswith((".", "calibration"))
                    and f.resolve() not in excluded
                ):
                    found.append((f, p))
        else:
            raise RecordingError(f"{p}: no such file or directory")
    if not found:
        raise RecordingError(f"no recording files under {[str(p) for p in paths]}")
    return found


def read_label_file(path: str | os.PathLike) -> dict[str, str]:
    """A sidecar CSV of ``file,label`` rows (optional header) -> {file: label}."""
    path = Path(path)
    if not path.is_file():
        raise SpecError(path, None, "no such labels file")
    out: dict[str, str] = {}
    with path.open(newline="") as fh:
        for lineno, row in enumerate(csv.reader(fh), start=1):
            if not row or row[0].strip().startswith("#"):
                continue
            if len(row) != 2 or not row[0].strip() or not row[1].strip():
                raise SpecError(path, f"line {lineno}", "expected 'file,label'")
            if lineno == 1 and [c.strip().lower() for c in row] == ["file", "label"]:
                continue
            out[row[0].strip()] = row[1].strip()
    return out


def _label_from_table(table: dict[str, str], table_dir: Path, f: Path) -> str | None:
    keys = [str(f), f.name, f.stem]
    try:
        keys.insert(0, str(f.resolve().relative_to(table_dir.resolve())))
    except ValueError:
        pass
    for k in keys:
        if k in table:
            return table[k]
    return None


def _frame_labels(rec: Recording) -> list[str]:
    if rec.labels is None:
        return []
    return sorted({lab for lab in rec.labels if lab.strip().lower() not in NON_GRASP_LABELS})


ON_UNSEGMENTED = ("error", "skip", "steady")


@dataclass(frozen=True)
class SegmentNote:
    """What segmentation did with one file: ``action`` is phases, velocity, steady, whole or
    skipped; ``detail`` says why (for the per-file report)."""

    source: str
    action: str
    detail: str = ""


def one_grasp_segment(rec: Recording, values: np.ndarray, units: str, spec: FeatureSpec):
    """The grasp of a one-grasp recording: from phases, else the most displaced velocity hold."""
    seg, _action, _detail = segment_one(rec, values, units, spec, "error")
    return seg


def segment_one(rec: Recording, values: np.ndarray, units: str, spec: FeatureSpec,
                on_unsegmented: str = "error", typical_peak: float | None = None,
                subject_rest: np.ndarray | None = None):
    """(segment or None, action, detail) for a one-grasp recording under a policy.

    ``spec.segmentation`` picks the mode (phases, velocity, auto, steady, whole, peak; peak
    uses ``subject_rest``, else the spec's stored ``rest_posture``, when the file has no
    rest of its own). When the
    velocity segmenter finds no rest -> motion -> hold, ``on_unsegmented`` decides: ``error``
    raises, ``skip`` returns ``(None, "skipped", why)``, ``steady`` falls back to the steadiest
    window. ``typical_peak`` (raw values without thresholds) is the set's typical excursion,
    so a still file is not segmented against its own noise.
    """
    if on_unsegmented not in ON_UNSEGMENTED:
        raise GraspSimError(f"unknown --on-unsegmented {on_unsegmented!r} "
                            f"(known: {', '.join(ON_UNSEGMENTED)})")
    rate = sample_rate(rec)
    if len(values) == 0:
        raise RecordingError(f"{rec.source}: no frames")
    if spec.segmentation == "steady":
        seg = steady_segment(values, rate, spec)
        return seg, "steady", _steady_detail(rec, seg)
    if spec.segmentation == "whole":
        return whole_segment(values), "whole", f"{len(values)} frames"
    if spec.segmentation == "peak":
        ref = subject_rest if subject_rest is not None else spec.rest_posture
        seg = peak_segment(values, rate, spec, ref)
        own = "the subject's rest" if seg.rest_posture is not None else "its own rest"
        t = np.asarray(rec.times)
        return seg, "peak", (f"hold {float(t[seg.hold_start]):.2f}-{float(t[seg.key]):.2f} s "
                             f"from {own}")
    use_phases = spec.segmentation == "phases" or (
        spec.segmentation == "auto" and rec.phases is not None and "hold" in rec.phases
    )
    if use_phases:
        if rec.phases is None:
            raise RecordingError(f"{rec.source}: no phase column (segmentation: phases)")
        return segment_by_phases(rec.phases, rate, spec, rec.source), "phases", ""
    if units not in ("rad", "deg") and (spec.quiet_speed is None or spec.min_displacement is None):
        # raw values, no thresholds given: scale them by the set's (else this file's) excursion
        peak = typical_peak or _peak(values, rate, spec) or 1.0
        spec = replace(spec, quiet_speed=spec.quiet_speed or peak,
                       min_displacement=spec.min_displacement or 0.3 * peak)
    segs = find_segments(values, rate, spec, units)
    if segs:
        return max(segs, key=lambda s: _displacement(values, s)), "velocity", ""
    why = "no grasp found (rest -> motion -> hold)"
    if on_unsegmented == "skip":
        return None, "skipped", why
    if on_unsegmented == "steady":
        seg = steady_segment(values, rate, spec)
        return seg, "steady", f"{why}; {_steady_detail(rec, seg)}"
    raise RecordingError(f"{rec.source}: {why} in the stream (--on-unsegmented skip|steady, or "
                         "segmentation: steady|whole in the feature spec, for still files)")


def _peak(values: np.ndarray, rate: float, spec: FeatureSpec) -> float:
    """Largest RMS distance of any frame from the mean of the file's first ``rest_s``."""
    n0 = max(1, int(round(spec.rest_s * rate)))
    ref = values[:n0].mean(axis=0, dtype=np.float64)
    peak = -np.inf
    for a in range(0, len(values), 65536):  # in blocks: no frames-sized temporaries
        d = values[a : a + 65536] - ref
        peak = max(peak, float(np.sqrt(np.mean(d * d, axis=1)).max()))
    return peak


def _steady_detail(rec: Recording, seg) -> str:
    t = np.asarray(rec.times)
    t0, t1 = float(t[seg.hold_start]), float(t[seg.key])
    return f"steadiest window {t0:.2f}-{t1:.2f} s"


def _displacement(values: np.ndarray, seg) -> float:
    d = values[seg.key] - values[seg.rest_start : seg.rest_end].mean(axis=0)
    return float(np.sqrt(np.mean(d * d)))


def load_dataset(
    paths,
    spec: FeatureSpec | None = None,
    column_map=None,
    labels_file=None,
    on_unsegmented: str = "error",
    allow_out_of_range: bool = False,
) -> Dataset:
    """Read every recording under ``paths`` into a labelled feature set.

    ``on_unsegmented`` (error | skip | steady) is the policy for files where the velocity
    segmenter finds no grasp; ``Dataset.notes`` says what was done with each file.
    ``allow_out_of_range`` reads raw values outside the layout's range instead of refusing.
    """

    spec = spec or FeatureSpec()
    if on_unsegmented not in ON_UNSEGMENTED:
        raise GraspSimError(f"unknown --on-unsegmented {on_unsegmented!r} "
                            f"(known: {', '.join(ON_UNSEGMENTED)})")
    if spec.reference == "rest" and (
        spec.segmentation in ("steady", "whole") or on_unsegmented == "steady"
    ):
        raise SpecError("feature spec", "reference", "a steady or whole-file segment has no "
                        "rest posture: use reference: absolute with segmentation "
                        f"{spec.segmentation!r} / --on-unsegmented {on_unsegmented}")
    table = read_label_file(labels_file) if labels_file else None
    table_dir = Path(labels_file).parent if labels_file else Path(".")
    calibrations: dict[Path, object] = {}
    loaded, units_seen = [], set()
    for f, root in list_recordings(paths, exclude=[labels_file] if labels_file else ()):
        rec = read_recording(f, column_map=column_map, allow_out_of_range=allow_out_of_range)
        cal = None
        if spec.calibrate and rec.units == "raw":
            cal_path = find_calibration(f)
            if cal_path is not None:
                if cal_path not in calibrations:
                    calibrations[cal_path] = Calibration.load(cal_path)
                cal = calibrations[cal_path]
        values, units = recording_angles(rec, spec, cal)
        if len(values) == 0:
            raise RecordingError(f"{f}: no frames")
        units_seen.add(units)
        label, from_folder = _file_label(rec, f, root, table, table_dir)
        loaded.append((f, rec, values, units, label, from_folder))
    if len(units_seen) > 1:
        raise RecordingError(f"mixed units across recordings: {sorted(units_seen)} "
                             "(calibrate all or none)")
    if (units_seen == {"raw"} and (spec.quiet_speed is None or spec.min_displacement is None)
            and len(loaded) > 1 and spec.segmentation in ("auto", "velocity")):
        # raw values, no thresholds: scale them by the set's median excursion (a still file's
        # own excursion is its noise), and keep them in the spec the model will store
        peak = float(np.median([_peak(v, sample_rate(r), spec) for _f, r, v, *_ in loaded]))
        if peak > 0:
            spec = replace(spec, quiet_speed=spec.quiet_speed or peak,
                           min_displacement=spec.min_displacement or 0.3 * peak)
    subjects = [_subject(rec, f, from_folder) for f, rec, _v, _u, _l, from_folder in loaded]
    rests: dict[str, np.ndarray] = {}
    if spec.segmentation == "peak":
        # each subject's rest posture, found from the starts and ends of all their files (no
        # labels used); the set's overall rest is kept in the spec for single-file predict
        ends = [end_windows(v, sample_rate(r), spec) for _f, r, v, *_ in loaded]
        for subj in sorted(set(subjects)):
            rests[subj] = rest_posture(np.concatenate(
                [e for e, g in zip(ends, subjects, strict=True) if g == subj]))
        spec = replace(spec, rest_posture=tuple(rest_posture(np.concatenate(ends))))
    X, y, groups, sources, hashes, notes = [], [], [], [], {}, []
    for (f, rec, values, units, label, _ff), subject in zip(loaded, subjects, strict=True):
        seg, action, detail = segment_one(rec, values, units, spec, on_unsegmented,
                                          subject_rest=rests.get(subject))
        notes.append(SegmentNote(str(f), action, detail))
        if seg is None:
            continue
        X.append(feature_vector(values, seg, spec))
        y.append(label)
        groups.append(str(subject))
        sources.append(str(f))
        hashes[str(f)] = hashlib.sha256(f.read_bytes()).hexdigest()
    if not X:
        raise RecordingError(f"no grasp found in any of {len(loaded)} recording(s) "
                             f"(all skipped; try --on-unsegmented steady)")
    return Dataset(
        np.array(X), np.array(y), np.array(groups), tuple(sources), hashes,
        units_seen.pop(), spec, tuple(notes),
    )


def _subject(rec: Recording, f: Path, from_folder: bool) -> str:
    """The subject of a file: ``meta["subject"]``, else the folder above its label folder."""
    subject = rec.meta.get("subject")
    if subject is None:
        folder = f.parent.parent if from_folder else f.parent
        subject = folder.name
    return str(subject)


def segmentation_counts(notes) -> dict[str, int]:
    """How many files each segmentation action handled, e.g. {"velocity": 410, "steady": 80}."""
    return dict(sorted(Counter(n.action for n in notes).items()))


def _file_label(rec, f: Path, root: Path, table, table_dir) -> tuple[str, bool]:
    if table is not None:
        label = _label_from_table(table, table_dir, f)
        if label is not None:
            return label, False
    labels = _frame_labels(rec)
    if len(labels) == 1:
        return labels[0], False
    if len(labels) > 1:
        raise RecordingError(
            f"{f}: the label column holds several grasps {labels}; give one grasp per file"
        )
    for key in ("grasp_type", "label"):
        if rec.meta.get(key):
            return str(rec.meta[key]), False
    if f.parent.resolve() != root.resolve():
        return f.parent.name, True
    raise RecordingError(
        f"{f}: no label (give a label column, --labels FILE, or put it in DATA/<label>/)"
    )


def with_thresholds(spec: FeatureSpec, data: Dataset) -> FeatureSpec:
    """The spec with velocity thresholds filled from the data's typical hold displacement."""
    if spec.quiet_speed is not None and spec.min_displacement is not None:
        return spec
    typical = float(np.median(np.sqrt(np.mean(data.X**2, axis=1))))
    if data.units == "rad" and spec.reference == "rest":
        return spec  # angle defaults apply
    return replace(
        spec,
        # the ratios of the angle defaults (0.2 rad/s, 0.12 rad) to the shipped data's 0.59 rad
        quiet_speed=spec.quiet_speed or 0.35 * typical,
        min_displacement=spec.min_displacement or 0.2 * typical,
    )
