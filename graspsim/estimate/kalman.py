"""Kalman joint-angle filter of seed 001 (Eq. 1), plain numpy.

State x_k: the joint angles of the last ``lags`` samples (10 x 6 at 60 Hz = 0.1 s), newest
first; observation y_k: sensor signals with the zero-pose bias removed. A (only its first block
row is free: the rest shifts the history), Q, H and R are fitted by least squares on
calibration data (angles and signals recorded together). The filter runs with the
steady-state gain (the limit of the Riccati recursion), so a frame costs two small mat-vecs.

``centre=True`` fits the model about the calibration data's mean angles and signals (Eq. 1
with an intercept). The seed's model has none: its AR dynamics must then carry the mean
posture with near-unit roots, and a direction the sensors cannot see (the stretch glove's
common index-middle abduction) keeps whatever value it drifted to instead of relaxing to what
the calibration motion makes likely given the rest of the hand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def stack_lags(angles: np.ndarray, lags: int) -> np.ndarray:
    """Rows [q_k, q_{k-1}, ..., q_{k-lags+1}] for k = lags-1 .. n-1 ((n-lags+1), d*lags)."""
    n = len(angles)
    return np.hstack([angles[lags - 1 - i:n - i] for i in range(lags)])


@dataclass
class KalmanModel:
    """Fitted system matrices of Eq. 1 and the steady-state gain."""

    A: np.ndarray
    Q: np.ndarray
    H: np.ndarray
    R: np.ndarray
    n_joints: int
    lags: int
    K: np.ndarray | None = None
    q_mean: np.ndarray | None = None  # (d,) angles the state is centred on (centre=True)
    y_mean: np.ndarray | None = None  # (m,) the observation at q_mean

    def __post_init__(self) -> None:
        if self.K is None:
            self.K = steady_state_gain(self.A, self.Q, self.H, self.R)
        if self.q_mean is None:
            self.q_mean = np.zeros(self.n_joints)
        if self.y_mean is None:
            self.y_mean = np.zeros(self.H.shape[0])

    def save(self, path) -> None:
        """Write the model as .npz (no pickle)."""
        from pathlib import Path

        from graspsim.safety import atomic_output

        path = Path(path)
        if path.suffix != ".npz":  # np.savez's own rule, kept
            path = path.with_name(path.name + ".npz")
        with atomic_output(path) as tmp:
            np.savez_compressed(tmp, A=self.A, Q=self.Q, H=self.H, R=self.R, K=self.K,
                                shape=np.array([self.n_joints, self.lags]),
                                q_mean=self.q_mean, y_mean=self.y_mean)

    @classmethod
    def load(cls, path) -> KalmanModel:
        """Read a model written by ``save``."""
        with np.load(path, allow_pickle=False) as d:
            n, lags = (int(v) for v in d["shape"])
            means = {k: d[k] for k in ("q_mean", "y_mean") if k in d.files}
            return cls(d["A"], d["Q"], d["H"], d["R"], n, lags, d["K"], **means)


def fit_kalman(angles: list[np.ndarray], signals: list[np.ndarray], lags: int = 6,
               ridge: float = 1e-6, centre: bool = False) -> KalmanModel:
    """Least-squares A, Q, H, R from calibration sessions (angles (n, d) and signals (n, m));
    ``centre``: about their mean angles and signals (an intercept)."""
    if not angles or len(angles) != len(signals):
        raise ValueError("need matching, non-empty lists of angle and signal arrays")
    for q, y in zip(angles, signals, strict=False):
        if len(q) != len(y) or len(q) <= lags + 1:
            raise ValueError(f"angles {q.shape} and signals {y.shape} must match in length")
    d = angles[0].shape[1]
    q_mean, y_mean = np.zeros(d), np.zeros(np.asarray(signals[0]).shape[1])
    if centre:
        q_mean = np.vstack(angles).astype(float).mean(axis=0)
        y_mean = np.vstack(signals).astype(float).mean(axis=0)
    X0, X1, Xs, Ys = [], [], [], []
    for q, y in zip(angles, signals, strict=False):
        X = stack_lags(np.asarray(q, float) - q_mean, lags)
        X0.append(X[:-1])
        X1.append(X[1:])
        Xs.append(X)
        Ys.append(np.asarray(y, float)[lags - 1:] - y_mean)
    X0, X1 = np.vstack(X0), np.vstack(X1)
    Xall = np.vstack(Xs)
    Y = np.vstack(Ys)
    n = d * lags
    G = X0.T @ X0 + ridge * len(X0) * np.eye(n)
    A1 = np.linalg.solve(G, X0.T @ X1[:, :d]).T
    A = np.zeros((n, n))
    A[:d] = A1
    A[d:, :-d] = np.eye(n - d)
    W = X1[:, :d] - X0 @ A1.T
    Q = np.zeros((n, n))
    Q[:d, :d] = np.cov(W.T)
    Q += 1e-10 * np.eye(n)
    Gx = Xall.T @ Xall + ridge * len(Xall) * np.eye(n)
    H = np.linalg.solve(Gx, Xall.T @ Y).T
    V = Y - Xall @ H.T
    R = np.cov(V.T) + 1e-9 * np.eye(Y.shape[1])
    return KalmanModel(A, Q, H, R, d, lags, q_mean=q_mean, y_mean=y_mean)


def steady_state_gain(A, Q, H, R, iters: int = 2000, tol: float = 1e-12) -> np.ndarray:
    """The limit of the Kalman gain: iterate the Riccati recursion until P settles."""
    n = A.shape[0]
    P = np.eye(n) * 1e-2
    K = np.zeros((n, H.shape[0]))
    for _ in range(iters):
        Pp = A @ P @ A.T + Q
        S = H @ Pp @ H.T + R
        K = np.linalg.solve(S, H @ Pp).T
        P_new = Pp - K @ H @ Pp
        if np.max(np.abs(P_new - P)) < tol:
            break
        P = P_new
    return K


class KalmanFilter:
    """Run a fitted model frame by frame; ``step(y)`` returns the current joint angles."""

    def __init__(self, model: KalmanModel):
        self.model = model
        self.x = np.zeros(model.A.shape[0])
        self._F = model.A - model.K @ model.H @ model.A  # x <- F x + K (y - y_mean)
        self._K = model.K
        self._q0 = np.asarray(model.q_mean, float)
        self._y0 = np.asarray(model.y_mean, float)
        self.reset()

    def reset(self) -> None:
        """Back to the zero pose."""
        self.x[:] = np.tile(-self._q0, self.model.lags)

    def step(self, y: np.ndarray) -> np.ndarray:
        """One frame: predict with A, correct with the steady-state gain; joint angles (d,)."""
        self.x = self._F @ self.x + self._K @ (y - self._y0)
        return self.x[:self.model.n_joints] + self._q0

    def run(self, signals: np.ndarray) -> np.ndarray:
        """Filter a whole signal array (n, m) -> joint angles (n, d)."""
        out = np.empty((len(signals), self.model.n_joints))
        for k, y in enumerate(np.asarray(signals, float)):
            out[k] = self.step(y)
        return out
