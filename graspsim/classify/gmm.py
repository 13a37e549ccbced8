"""Per-class Gaussian-mixture grasp classifier (seed 002, eq. 1-4) as a scikit-learn estimator.

One ``GaussianMixture`` per class, fitted by EM from a k-means start on standardised
features; a sample goes to the class of highest ``log p(x | lambda_v) + log P(v)``.
``n_components="bic"`` picks each class's mixture size (1..``max_components``) by BIC.

Defaults (``n_components=5`` as in seed 002, ``covariance_type="tied"``, ``reg_covar=0.1``)
were chosen by cross-validation on the shipped recordings at seed 002's 20 samples per class
(docs/classifiers.md): five full-covariance components on 20 samples are degenerate
(facts.md section 9); one covariance shared by a class's components, regularised by 0.1 on
standardised features, keeps five means per class and stays well conditioned.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.mixture import GaussianMixture
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data
from threadpoolctl import threadpool_limits

COVARIANCE_TYPES = ("full", "tied", "diag", "spherical")
_ONE = np.ones(1)


class GMMGraspClassifier(ClassifierMixin, BaseEstimator):
    """One Gaussian mixture per class; argmax of log-likelihood plus log prior."""

    def __init__(
        self,
        n_components: int | str = 5,
        covariance_type: str = "tied",
        reg_covar: float = 0.1,
        max_components: int = 5,
        max_iter: int = 200,
        tol: float = 1e-4,
        n_init: int = 1,
        priors: str = "empirical",
        standardize: bool = True,
        random_state: int | np.random.Generator | None = None,
    ):
        self.n_components = n_components
        self.covariance_type = covariance_type
        self.reg_covar = reg_covar
        self.max_components = max_components
        self.max_iter = max_iter
        self.tol = tol
        self.n_init = n_init
        self.priors = priors
        self.standardize = standardize
        self.random_state = random_state

    # -- fitting ---------------------------------------------------------------------------
    def _check_params(self) -> None:
        if self.covariance_type not in COVARIANCE_TYPES:
            raise ValueError(f"covariance_type must be one of {COVARIANCE_TYPES}")
        if isinstance(self.n_components, str):
            if self.n_components != "bic":
                raise ValueError('n_components must be a positive int or "bic"')
            if int(self.max_components) < 1:
                raise ValueError("max_components must be >= 1")
        elif int(self.n_components) < 1:
            raise ValueError("n_components must be >= 1")
        if not float(self.reg_covar) >= 0:
            raise ValueError("reg_covar must be >= 0")
        if self.priors not in ("empirical", "uniform"):
            raise ValueError('priors must be "empirical" or "uniform"')

    def fit(self, X, y) -> GMMGraspClassifier:
        """Fit one mixture per class on standardised features."""
        self._check_params()
        X, y = validate_data(self, X, y, dtype=np.float64, ensure_min_samples=2)
        check_classification_targets(y)
        self.classes_, y_idx = np.unique(y, return_inverse=True)
        if len(self.classes_) < 2:
            raise ValueError("GMMGraspClassifier needs at least 2 classes")
        seed = _seed_from(self.random_state)
        if self.standardize:
            self.scaler_mean_ = X.mean(axis=0)
            scale = X.std(axis=0)
            self.scaler_scale_ = np.where(scale > 1e-12 * max(1.0, np.abs(X).max()), scale, 1.0)
        else:
            self.scaler_mean_ = np.zeros(X.shape[1])
            self.scaler_scale_ = np.ones(X.shape[1])
        Z = (X - self.scaler_mean_) / self.scaler_scale_
        counts = np.bincount(y_idx, minlength=len(self.classes_))
        if self.priors == "empirical":
            self.class_log_prior_ = np.log(counts / counts.sum())
        else:
            self.class_log_prior_ = np.full(len(self.classes_), -np.log(len(self.classes_)))
        self.mixtures_ = []
        # tiny matrices: multi-threaded BLAS only adds overhead (35x slower on a busy 2-core box)
        with threadpool_limits(limits=1, user_api="blas"):
            for k in range(len(self.classes_)):
                self.mixtures_.append(self._fit_class(Z[y_idx == k], seed + k))
        self.n_components_ = np.array([m.n_components for m in self.mixtures_])
        self.n_iter_ = np.array([max(1, int(m.n_iter_)) for m in self.mixtures_])
        self._build_scorer()
        return self

    def _new_mixture(self, n: int, seed: int) -> GaussianMixture:
        return GaussianMixture(
            n_components=n,
            covariance_type=self.covariance_type,
            reg_covar=float(self.reg_covar),
            max_iter=int(self.max_iter),
            tol=float(self.tol),
            n_init=int(self.n_init),
            init_params="kmeans",
            random_state=seed,
        )

    def _fit_class(self, Zk: np.ndarray, seed: int) -> GaussianMixture:
        n_distinct = len(np.unique(Zk, axis=0))
        if self.n_components == "bic":
            best, best_bic = None, np.inf
            for n in range(1, min(int(self.max_components), n_distinct) + 1):
                gm = self._new_mixture(n, seed).fit(Zk)
                bic = gm.bic(Zk)
                if bic < best_bic:
                    best, best_bic = gm, bic
            return best
        n = max(1, min(int(self.n_components), n_distinct))
        return self._new_mixture(n, seed).fit(Zk)

    # -- scoring ---------------------------------------------------------------------------
    def _build_scorer(self) -> None:
        """Fold standardisation, every component, weight and prior into one matrix.

        Component k of class c scores a raw vector x as
        ``s_k = log w_k + log P(c) + log N(x) = x1^T Q_k x1`` with ``x1 = [x, 1]`` (a
        quadratic form: Mahalanobis term, linear term and constants), so one product of
        ``outer(x1, x1)`` with the stacked ``Q_k`` scores all components at once.
        """
        d = len(self.scaler_mean_)
        inv_scale = 1.0 / self.scaler_scale_
        shift = self.scaler_mean_ * inv_scale
        jac = -np.log(self.scaler_scale_).sum()
        cols, member = [], []
        for c, gm in enumerate(self.mixtures_):
            chol = _full_precision_cholesky(gm, d)
            for k in range(gm.n_components):
                W = inv_scale[:, None] * chol[k]  # x @ W - b = (z - mu_k) @ P_k
                bk = (shift + gm.means_[k]) @ chol[k]
                log_det = np.log(np.abs(np.diag(chol[k]))).sum()
                const = (np.log(gm.weights_[k]) + self.class_log_prior_[c] + log_det
                         - 0.5 * d * np.log(2 * np.pi) + jac)
                Q = np.empty((d + 1, d + 1))
                Q[:d, :d] = -0.5 * (W @ W.T)
                Q[:d, d] = Q[d, :d] = 0.5 * (W @ bk)
                Q[d, d] = const - 0.5 * bk @ bk
                cols.append(Q.ravel())
                member.append(c)
        self._Q = np.ascontiguousarray(np.array(cols).T)  # ((d+1)^2, n_components_total)
        self._member = np.zeros((len(member), len(self.mixtures_)))
        self._member[np.arange(len(member)), member] = 1.0

    def class_log_likelihood(self, X) -> np.ndarray:
        """Per-class ``log p(x | lambda_v)`` (eq. 3) of raw features, shape (n, n_classes)."""
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        Z = (X - self.scaler_mean_) / self.scaler_scale_
        jac = -np.log(self.scaler_scale_).sum()  # density of X, not of the standardised Z
        return np.column_stack([gm.score_samples(Z) for gm in self.mixtures_]) + jac

    def _joint_log_likelihood(self, X) -> np.ndarray:
        return self.class_log_likelihood(X) + self.class_log_prior_

    def predict_log_proba(self, X) -> np.ndarray:
        """Log posterior class probabilities (columns follow ``classes_``)."""
        check_is_fitted(self)
        jll = self._joint_log_likelihood(X)
        return jll - logsumexp(jll, axis=1, keepdims=True)

    def predict_proba(self, X) -> np.ndarray:
        """Posterior class probabilities from log-likelihoods and log priors via logsumexp."""
        return np.exp(self.predict_log_proba(X))

    def predict(self, X) -> np.ndarray:
        """Class of the highest posterior (eq. 4 with priors)."""
        check_is_fitted(self)
        return self.classes_[np.argmax(self._joint_log_likelihood(X), axis=1)]

    def score_one(self, x: np.ndarray) -> np.ndarray:
        """Posterior probabilities of one raw feature vector, pure numpy (streaming path)."""
        x1 = np.concatenate((x, _ONE))
        s = np.dot((x1[:, None] * x1).reshape(-1), self._Q)
        s -= s.max()
        np.exp(s, out=s)
        p = np.dot(s, self._member)
        p /= p.sum()
        return p

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = True
        return tags


def _full_precision_cholesky(gm: GaussianMixture, d: int) -> np.ndarray:
    """The (k, d, d) precision Cholesky factors of any covariance type."""
    k, pc = gm.n_components, gm.precisions_cholesky_
    if gm.covariance_type == "full":
        return pc
    if gm.covariance_type == "tied":
        return np.broadcast_to(pc, (k, d, d)).copy()
    if gm.covariance_type == "diag":
        return np.stack([np.diag(row) for row in pc])
    return np.stack([np.eye(d) * v for v in pc])


def _seed_from(random_state) -> int:
    """An int seed from an int, a Generator or None (None -> 0, deterministic)."""
    if random_state is None:
        return 0
    if isinstance(random_state, np.random.Generator):
        return int(random_state.integers(0, 2**31 - 1))
    if isinstance(random_state, np.random.RandomState):
        return int(random_state.randint(0, 2**31 - 1))
    return int(random_state)
