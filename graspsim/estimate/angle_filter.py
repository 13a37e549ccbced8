"""The Eq. 1 Kalman filter offered for CyberGlove streams (``graspsim run --filter kalman``).

The CyberGlove's calibration already maps raw counts to angles, so here the observation is
the calibrated angle vector itself (H = [I 0 ...]) and the state is the last ``lags`` angle
vectors. Fitted from a calibration session (poses held and moved between), each channel
with its own dynamics: R is the sensor noise, from frame-to-frame differences within the
holds (median absolute deviation, so dropouts and slow tremor do not count); A's first block
row is least squares on the session's angle sequence; Q is the residual variance with the
noise part removed (method of moments, floored at a tenth of it).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from graspsim.errors import RecordingError
from graspsim.estimate.kalman import KalmanFilter, KalmanModel, stack_lags
from graspsim.types import GloveFrame, Recording


def fit_angle_kalman(angles: np.ndarray, hold_mask: np.ndarray, lags: int = 3,
                     source: str = "<calibration>") -> KalmanModel:
    """Fit the angle filter from calibrated angles (n, d) and which frames are holds (n,)."""
    angles = np.asarray(angles, float)
    hold_mask = np.asarray(hold_mask, bool)
    n, d = angles.shape
    if n < 10 * lags or hold_mask.sum() < 10:
        raise RecordingError(f"{source}: too short for a Kalman fit ({n} frames, "
                             f"{int(hold_mask.sum())} held)")
    # noise: half the variance of frame-to-frame differences within the holds (white sensor
    # noise doubles in a difference; the slow tremor of a held pose hardly shows)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], hold_mask.astype(np.int8), [0]])))
    dev = [np.diff(angles[a:b], axis=0) for a, b in zip(edges[::2], edges[1::2], strict=True)
           if b - a > 3]
    diffs = np.vstack(dev)  # robust scale (MAD): a sensor dropout in a hold is not noise
    mad = 1.4826 * np.median(np.abs(diffs - np.median(diffs, axis=0)), axis=0)
    R = np.diag(np.maximum(mad ** 2 / 2, 1e-10))
    X = stack_lags(angles, lags)
    X0, X1 = X[:-1], X[1:, :d]
    m = d * lags
    # each channel predicted from its own history only: a calibration session holds ten poses,
    # far too few to learn cross-channel dynamics without inventing them
    A1 = np.zeros((d, m))
    for c in range(d):
        cols = c + d * np.arange(lags)
        Z = X0[:, cols]
        A1[c, cols] = np.linalg.solve(Z.T @ Z + 1e-6 * len(Z) * np.eye(lags), Z.T @ X1[:, c])
    W = X1 - X0 @ A1.T
    Rl = np.kron(np.eye(lags), R)
    var_w = np.var(W, axis=0)
    Qd = np.diag(np.maximum(var_w - np.diag(R) - np.diag(A1 @ Rl @ A1.T), 0.1 * var_w))
    A = np.zeros((m, m))
    A[:d] = A1
    A[d:, :-d] = np.eye(m - d)
    Q = np.zeros((m, m))
    Q[:d, :d] = Qd
    Q += 1e-10 * np.eye(m)
    H = np.zeros((d, m))
    H[:, :d] = np.eye(d)
    return KalmanModel(A, Q, H, R, d, lags)


def fit_from_calibration(rec: Recording, calibration) -> KalmanModel:
    """Fit from a labelled calibration recording (``phase`` column: reach / hold)."""
    if rec.phases is None:
        raise RecordingError(f"{rec.source}: a calibration session needs a phase column "
                             "(reach/hold) to fit the Kalman filter")
    angles = calibration.apply(rec.values, rec.channels) if rec.units == "raw" else (
        rec.values if rec.units == "rad" else np.deg2rad(rec.values))
    return fit_angle_kalman(angles, np.asarray(rec.phases) == "hold", source=rec.source)


def filtered(frames: Iterator[GloveFrame], model: KalmanModel, calibration=None
             ) -> Iterator[GloveFrame]:
    """Calibrate (if given) and filter each frame; frames come out in radians."""
    kf = KalmanFilter(model)
    first = True
    for frame in frames:
        v = np.asarray(frame.values, float)
        angles = calibration.apply(v, frame.channels) if calibration is not None else v
        if first:  # start from the first reading, not from zero
            kf.x[:] = np.tile(angles, model.lags)
            first = False
            out = angles
        else:
            out = kf.step(angles).copy()
        yield GloveFrame(frame.time, frame.seq, out, frame.channels, "rad", frame.status)


def synthetic_calibration_filter(seed: int = 0, rate_hz: float = 100.0) -> KalmanModel:
    """A filter fitted on a synthetic subject's calibration session (when none is given)."""
    from graspsim.glove.synthetic import make_subject, synthesize_calibration

    rng = np.random.default_rng(seed)
    subject = make_subject("kalman-calibration", rng)
    rec = synthesize_calibration(subject, rng, rate_hz=rate_hz)
    return fit_from_calibration(rec, subject.sensor.true_calibration())


def filter_source(source, model: KalmanModel):
    """Wrap a pipeline SessionSource so its frames come out calibrated and filtered (rad)."""
    if tuple(source.channels) != tuple(source.channels[:model.n_joints]) or \
            len(source.channels) != model.n_joints:
        raise RecordingError(f"{source.name}: the Kalman filter was fitted for "
                             f"{model.n_joints} channels, the source has {len(source.channels)}")
    calibration = source.calibration if source.units == "raw" else None
    source.frames = filtered(source.frames, model, calibration)
    source.calibration, source.units = None, "rad"
    return source


def kalman_filtered_source(source, filter_session: str | None = None, seed: int = 0):
    """``--filter kalman``: fit from ``filter_session`` (or a synthetic one) and wrap ``source``."""
    if filter_session:
        from graspsim.glove.recording_io import read_recording

        rec = read_recording(filter_session)
        if source.calibration is None:
            raise RecordingError(f"{filter_session}: --filter kalman needs the stream's "
                                 "calibration (--calibration) to calibrate the session")
        model = fit_from_calibration(rec, source.calibration)
    else:
        model = synthetic_calibration_filter(seed, source.rate_hz)
    return filter_source(source, model)
