"""Bayesian refinement of bone lengths while the wearer moves through the poses (Eqs. 6-10).

Across subjects, the mean and variance of the signals during the eight refinement poses are
fitted linearly to the bone lengths, mu ~ M x (Eq. 7) and Diag(sigma) ~ V x (Eq. 8), each with
an intercept and a ridge (13 subjects, 10 bones: an unregularised fit interpolates). Each new
signal sample then updates the estimate and its covariance recursively (Eqs. 9-10).

Taken literally, Eqs. 9-10 treat thousands of correlated samples as independent evidence and
converge on the population fit M x, whose between-subject residual they ignore. With
``subject_bias=True`` (the default) the state is augmented by the wearer's own offset from
the population fit, e ~ N(0, Diag(residual variance of Eq. 7)), observed through [M I]: the same
recursion, but the posterior can no longer be more certain than the fit allows.
"""

from __future__ import annotations

import numpy as np
from sklearn.linear_model import RidgeCV


class SignalLikelihood:
    """p(y | x): per-sample signal mean M x + m0 and diagonal variance V x + v0 (Eqs. 7-8)."""

    def fit(self, bones_mm: np.ndarray, signals: list[np.ndarray]) -> SignalLikelihood:
        """Fit from subjects' bones (n, 10) and their refinement-pose signals (k_i, 9) each."""
        X = np.asarray(bones_mm, float)
        mu = np.array([np.mean(s, axis=0) for s in signals])
        var = np.array([np.var(s, axis=0) for s in signals])
        self.x_mean_ = X.mean(axis=0)
        alphas = np.logspace(-2, 4, 25)
        m = RidgeCV(alphas=alphas).fit(X - self.x_mean_, mu)
        v = RidgeCV(alphas=alphas).fit(X - self.x_mean_, var)
        self.M_, self.m0_ = m.coef_, m.intercept_ - m.coef_ @ self.x_mean_
        self.V_, self.v0_ = v.coef_, v.intercept_ - v.coef_ @ self.x_mean_
        self.var_floor_ = 0.05 * var.min(axis=0)
        resid = mu - ((X - self.x_mean_) @ self.M_.T + m.intercept_)
        dof = max(len(X) - 2, 1)
        self.bias_var_ = np.maximum((resid ** 2).sum(axis=0) / dof, 1e-6)
        return self

    def mean(self, x: np.ndarray) -> np.ndarray:
        """Predicted signal mean for bones x (mm)."""
        return self.M_ @ x + self.m0_

    def variance(self, x: np.ndarray) -> np.ndarray:
        """Predicted per-channel signal variance for bones x (mm), floored positive."""
        return np.maximum(self.V_ @ x + self.v0_, self.var_floor_)


def refine(x0: np.ndarray, P0: np.ndarray, samples: np.ndarray, lik: SignalLikelihood,
           every: int = 1, subject_bias: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Run Eqs. 9-10 over signal samples (k, 9); return the estimate after each and final P."""
    nx, ny = len(x0), lik.M_.shape[0]
    if subject_bias:
        x = np.concatenate([np.asarray(x0, float), np.zeros(ny)])
        P = np.zeros((nx + ny, nx + ny))
        P[:nx, :nx] = P0
        P[nx:, nx:] = np.diag(lik.bias_var_)
        M = np.hstack([lik.M_, np.eye(ny)])
    else:
        x, P, M = np.asarray(x0, float).copy(), np.asarray(P0, float).copy(), lik.M_
    I = np.eye(len(x))
    out = np.empty((len(samples), nx))
    for k, y in enumerate(np.asarray(samples, float)):
        if k % every == 0:
            S = M @ P @ M.T + np.diag(lik.variance(x[:nx]))
            K = np.linalg.solve(S, M @ P).T  # P M^T S^-1 (S and P symmetric)
            x = x + K @ (y - lik.m0_ - M @ x)
            P = (I - K @ M) @ P
        out[k] = x[:nx]
    return out, P[:nx, :nx]
