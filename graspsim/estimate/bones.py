"""Initial bone lengths from the worn zero-pose signal: Gaussian-process regression (seed 001).

The feature of a session is the initial signal: mean counts while worn at the zero pose minus
the mean at rest of the same donning, averaged over donnings (9 values). The regression has a
quadratic mean (ridge least squares on [z, z^2] of the standardised feature, the ridge chosen
by leave-one-out inside the training set) and a squared-exponential GP on its residuals.
"""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
from sklearn.linear_model import RidgeCV

from graspsim.errors import RecordingError
from graspsim.types import Recording


def label_runs(rec: Recording, label: str) -> list[slice]:
    """Contiguous runs of frames with this label, as slices."""
    if rec.labels is None:
        raise RecordingError(f"{rec.source}: the session has no label column (worn/rest/...)")
    lab = np.asarray(rec.labels)
    hit = np.concatenate([[False], lab == label, [False]])
    edges = np.flatnonzero(np.diff(hit.astype(np.int8)))
    return [slice(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=False)]


def initial_signal(rec: Recording, settle: int = 15) -> np.ndarray:
    """Worn-minus-rest counts per channel, averaged over the donnings of a session (9,)."""
    worn, rest = label_runs(rec, "worn"), label_runs(rec, "rest")
    if not worn or not rest:
        raise RecordingError(f"{rec.source}: a don/doff session needs 'worn' and 'rest' frames "
                             f"(found {len(worn)} worn and {len(rest)} rest runs)")
    diffs = []
    for w in worn:
        before = [r for r in rest if r.stop <= w.start]
        after = [r for r in rest if r.start >= w.stop]
        r = before[-1] if before else after[0]
        settled = w.start + settle if w.stop - w.start > 2 * settle else w.start
        worn_mean = rec.values[settled:w.stop].mean(axis=0)
        diffs.append(worn_mean - rec.values[r].mean(axis=0))
    return np.mean(diffs, axis=0)


def zero_pose_signal(rec: Recording) -> np.ndarray:
    """Median counts over the first half of the last worn zero-pose run (the bias of Eq. 1)."""
    runs = label_runs(rec, "worn")
    if not runs:
        raise RecordingError(f"{rec.source}: no 'worn' (zero pose) frames to remove the bias")
    r = runs[-1]
    return np.median(rec.values[r.start:max(r.start + 1, (r.start + r.stop) // 2)], axis=0)


class BoneLengthGP:
    """Bone lengths (mm) from initial signals: quadratic mean + squared-exponential GP."""

    def __init__(self, random_state: int = 0, n_restarts: int = 1):
        self.random_state = random_state
        self.n_restarts = n_restarts

    def _design(self, X: np.ndarray) -> np.ndarray:
        z = (np.atleast_2d(X) - self.x_mean_) / self.x_std_
        return np.hstack([z, z * z])

    def fit(self, X: np.ndarray, Y: np.ndarray) -> BoneLengthGP:
        """Fit on initial signals X (n, 9) and bone lengths Y (n, 10, mm)."""
        X, Y = np.asarray(X, float), np.asarray(Y, float)
        if X.ndim != 2 or Y.ndim != 2 or len(X) != len(Y) or len(X) < 3:
            raise ValueError(f"need >= 3 matching rows, got X {X.shape}, Y {Y.shape}")
        self.x_mean_, self.x_std_ = X.mean(axis=0), np.maximum(X.std(axis=0), 1e-9)
        self.mean_ = RidgeCV(alphas=np.logspace(-3, 3, 25)).fit(self._design(X), Y)
        resid = Y - self.mean_.predict(self._design(X))
        self.resid_scale_ = np.maximum(resid.std(axis=0), 1e-6)
        kernel = (ConstantKernel(1.0, (1e-3, 1e2)) * RBF(3.0, (0.05, 100.0))
                  + WhiteKernel(0.5, (1e-4, 10.0)))
        self.gp_ = GaussianProcessRegressor(kernel, normalize_y=False,
                                            n_restarts_optimizer=self.n_restarts,
                                            random_state=self.random_state)
        z = (X - self.x_mean_) / self.x_std_
        with warnings.catch_warnings():  # a length scale at its bound is fine with 12 subjects
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.gp_.fit(z, resid / self.resid_scale_)
        return self

    def predict(self, X: np.ndarray, return_std: bool = False):
        """Bone lengths (n, 10, mm), and with ``return_std`` their predictive std (n, 10)."""
        X = np.atleast_2d(np.asarray(X, float))
        z = (X - self.x_mean_) / self.x_std_
        mean = self.mean_.predict(self._design(X))
        r, s = self.gp_.predict(z, return_std=True)
        out = mean + r * self.resid_scale_
        if not return_std:
            return out
        s = np.asarray(s).reshape(len(X), -1)
        return out, s * self.resid_scale_


def leave_one_out(X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leave-one-subject-out predictions and predictive std of the bone lengths (n, 10)."""
    n = len(X)
    pred, std = np.zeros_like(Y, dtype=float), np.zeros_like(Y, dtype=float)
    for i in range(n):
        keep = np.arange(n) != i
        gp = BoneLengthGP().fit(X[keep], Y[keep])
        p, s = gp.predict(X[i:i + 1], return_std=True)
        pred[i], std[i] = p[0], s[0]
    return pred, std


def auto_label(rec: Recording, rest_margin: float = 300.0, still_std: float = 40.0,
               window: int = 30) -> Recording:
    """Label an unlabelled live session: ``rest`` (glove off), ``worn`` (still at zero pose
    right after a donning) and ``motion`` (everything after the last donning's still part).

    Rest frames sit within ``rest_margin`` counts of every channel's floor; a worn run is the
    still stretch (moving std below ``still_std``) that follows a rest run.
    """
    v = np.asarray(rec.values, float)
    if len(v) < 4 * window:
        raise RecordingError(f"{rec.source}: {len(v)} frames is too short for a session")
    floor = np.percentile(v, 1, axis=0)
    rest = np.all(v < floor + rest_margin, axis=1)
    pad = np.pad(v, ((window // 2, window - window // 2 - 1), (0, 0)), mode="edge")
    c1 = np.cumsum(np.vstack([np.zeros((1, v.shape[1])), pad]), axis=0)
    c2 = np.cumsum(np.vstack([np.zeros((1, v.shape[1])), pad ** 2]), axis=0)
    mean = (c1[window:] - c1[:-window]) / window
    std = np.sqrt(np.maximum((c2[window:] - c2[:-window]) / window - mean ** 2, 0.0))
    still = np.all(std < still_std, axis=1) & ~rest
    labels = np.full(len(v), "motion", dtype=object)
    labels[rest] = "rest"
    i, n = 0, len(v)
    last_worn_end = 0
    while i < n:
        if rest[i] or (i > 0 and not rest[i - 1]):
            i += 1
            continue
        j = i  # first frame after a rest run: the glove is on
        while j < n and still[j]:
            j += 1
        end = min(n, j)
        for k in range(i, end):
            labels[k] = "worn"
        last_worn_end = max(last_worn_end, end)
        i = max(end, i + 1)
    for k in range(last_worn_end):
        if labels[k] == "motion":
            labels[k] = "worn" if not rest[k] else "rest"
    if not (labels == "rest").any() or not (labels == "worn").any():
        raise RecordingError(f"{rec.source}: found no don/doff (rest, then still worn) frames; "
                             "a personalise session starts with the glove off, then on")
    return type(rec)(rec.times, rec.values, rec.channels, rec.units, rec.layout, rec.rate_hz,
                     tuple(str(x) for x in labels), rec.phases, rec.meta, rec.source)
