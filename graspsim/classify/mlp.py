"""A small torch MLP grasp classifier with the same API as the GMM (CPU, seeded).

torch lives in the ``mlp`` extra and is imported only inside this module's functions, so
``import graspsim.classify`` works without it. Full-batch Adam on standardised features
with Gaussian input noise (``noise_shape="isotropic"``: ``input_noise`` standard deviations;
``"class"``: drawn from each sample's own class covariance plus ``noise_reg``, scaled by
``input_noise``, so the net learns to ignore the directions in which one class's samples
spread, as a per-class covariance does: subjects, sessions, sensor drift; the default).
Early stopping on a stratified validation split picks the epoch count, then
(``refit=True``) the network is retrained on all samples for that many epochs.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from graspsim.classify.gmm import _seed_from
from graspsim.errors import MissingExtraError


def torch_module():
    """The torch module, or one line naming the mlp extra when it is not installed."""
    try:
        import torch
    except ImportError:
        raise MissingExtraError("the mlp classifier needs torch, from the 'mlp' extra: "
                                "pip install 'graspsim[mlp]'") from None
    return torch


def build_network(n_in: int, hidden: tuple[int, ...], n_out: int, dropout: float = 0.0):
    """The torch module: Linear-ReLU(-Dropout) blocks and a linear output layer."""
    torch = torch_module()
    layers, width = [], n_in
    for h in hidden:
        layers += [torch.nn.Linear(width, int(h)), torch.nn.ReLU()]
        if dropout > 0:
            layers.append(torch.nn.Dropout(dropout))
        width = int(h)
    layers.append(torch.nn.Linear(width, n_out))
    return torch.nn.Sequential(*layers).to(torch.float64)


class MLPGraspClassifier(ClassifierMixin, BaseEstimator):
    """Multi-layer perceptron over standardised features, early-stopped, seeded."""

    def __init__(
        self,
        hidden: tuple[int, ...] = (64, 64),
        learning_rate: float = 1e-2,
        weight_decay: float = 1e-3,
        dropout: float = 0.1,
        max_epochs: int = 600,
        patience: int = 60,
        validation_fraction: float = 0.2,
        input_noise: float = 0.5,
        refit: bool = True,
        noise_shape: str = "class",
        noise_reg: float = 0.1,
        random_state: int | np.random.Generator | None = None,
    ):
        self.hidden = hidden
        self.learning_rate = learning_rate
        self.weight_decay = weight_decay
        self.dropout = dropout
        self.max_epochs = max_epochs
        self.patience = patience
        self.validation_fraction = validation_fraction
        self.input_noise = input_noise
        self.refit = refit
        self.noise_shape = noise_shape
        self.noise_reg = noise_reg
        self.random_state = random_state

    def fit(self, X, y) -> MLPGraspClassifier:
        """Train with Adam on the full batch; stop when validation loss stops improving."""
        torch = torch_module()
        X, y = validate_data(self, X, y, dtype=np.float64, ensure_min_samples=2)
        check_classification_targets(y)
        self.classes_, y_idx = np.unique(y, return_inverse=True)
        if len(self.classes_) < 2:
            raise ValueError("MLPGraspClassifier needs at least 2 classes")
        if not 0 <= float(self.validation_fraction) < 1:
            raise ValueError("validation_fraction must be in [0, 1)")
        seed = _seed_from(self.random_state)
        rng = np.random.default_rng(seed)
        self.scaler_mean_ = X.mean(axis=0)
        scale = X.std(axis=0)
        self.scaler_scale_ = np.where(scale > 1e-12 * max(1.0, np.abs(X).max()), scale, 1.0)
        Z = (X - self.scaler_mean_) / self.scaler_scale_
        if self.noise_shape not in NOISE_SHAPES:
            raise ValueError(f"noise_shape must be one of {NOISE_SHAPES}")
        self._noise_factor = (class_factors(Z, y_idx, float(self.noise_reg))
                              if self.noise_shape == "class" else None)
        train, val = _stratified_split(y_idx, float(self.validation_fraction), rng)
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # tiny full-batch problems: threading only adds overhead
        try:
            with torch.random.fork_rng(devices=[]):  # callers' torch RNG stays untouched
                torch.manual_seed(seed)
                net, epochs, best_loss, best_epoch = self._train(torch, Z, y_idx, train, val,
                                                                  seed)
                if self.refit and len(val):
                    # early stopping chose the epoch count; now learn from every sample
                    everything = np.arange(len(y_idx))
                    torch.manual_seed(seed)
                    net, epochs, _, _ = self._train(torch, Z, y_idx, everything, everything[:0],
                                                    seed, n_epochs=best_epoch)
        finally:
            torch.set_num_threads(threads)
        net.eval()
        self.network_ = net
        self.n_iter_ = epochs
        self.best_validation_loss_ = float(best_loss) if np.isfinite(best_loss) else None
        return self

    def _train(self, torch, Z, y_idx, train, val, seed, n_epochs=None):
        gen = torch.Generator().manual_seed(seed)
        net = build_network(Z.shape[1], tuple(self.hidden), len(self.classes_), self.dropout)
        with torch.no_grad():
            for p in net.parameters():
                if p.ndim == 2:
                    torch.nn.init.kaiming_uniform_(p, a=np.sqrt(5), generator=gen)
                else:
                    bound = 1.0 / np.sqrt(p.shape[0])
                    p.copy_(torch.rand(p.shape, generator=gen, dtype=p.dtype) * 2 * bound - bound)
        opt = torch.optim.Adam(
            net.parameters(), lr=float(self.learning_rate), weight_decay=float(self.weight_decay)
        )
        Zt, yt = torch.from_numpy(Z), torch.from_numpy(y_idx.astype(np.int64))
        loss_fn = torch.nn.CrossEntropyLoss()
        best_state, best_loss, since, epochs, best_epoch = None, np.inf, 0, 0, 0
        noise = float(self.input_noise)
        factor = (None if self._noise_factor is None
                  else torch.from_numpy(self._noise_factor))
        Ztr, ytr = Zt[train], yt[train]
        for epoch in range(int(n_epochs or self.max_epochs)):
            net.train()
            opt.zero_grad()
            if noise > 0:
                eps = torch.randn(Ztr.shape, generator=gen, dtype=Ztr.dtype)
                if factor is not None:  # shaped like each sample's own class spread
                    eps = torch.einsum("nd,nde->ne", eps, factor[ytr])
                inputs = Ztr + noise * eps
            else:
                inputs = Ztr
            loss = loss_fn(net(inputs), ytr)
            loss.backward()
            opt.step()
            epochs = epoch + 1
            if len(val) == 0:
                continue
            net.eval()
            with torch.no_grad():
                v = float(loss_fn(net(Zt[val]), yt[val]))
            if v < best_loss - 1e-6:
                best_loss, since, best_epoch = v, 0, epochs
                best_state = {k: t.detach().clone() for k, t in net.state_dict().items()}
            else:
                since += 1
                if since >= int(self.patience):
                    break
        if best_state is not None:
            net.load_state_dict(best_state)
        return net, epochs, best_loss, max(1, best_epoch)

    def decision_function_raw(self, X) -> np.ndarray:
        """Network logits for raw features, shape (n, n_classes)."""
        torch = torch_module()
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, reset=False)
        Z = (X - self.scaler_mean_) / self.scaler_scale_
        with torch.no_grad():
            return self.network_(torch.from_numpy(Z)).numpy()

    def predict_proba(self, X) -> np.ndarray:
        """Softmax class probabilities (columns follow ``classes_``)."""
        logits = self.decision_function_raw(X)
        logits = logits - logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)

    def predict(self, X) -> np.ndarray:
        """Class of the largest logit."""
        check_is_fitted(self)
        return self.classes_[np.argmax(self.decision_function_raw(X), axis=1)]

    def score_one(self, x: np.ndarray) -> np.ndarray:
        """Class probabilities of one raw feature vector, pure numpy (streaming path)."""
        layers = getattr(self, "_np_layers", None)
        if layers is None or layers[0] is not self.network_:
            linear = [m for m in self.network_ if type(m).__name__ == "Linear"]
            mats = [(m.weight.detach().numpy().T.copy(), m.bias.detach().numpy().copy())
                    for m in linear]
            self._np_layers = layers = (self.network_, mats)
        h = (np.asarray(x, dtype=np.float64) - self.scaler_mean_) / self.scaler_scale_
        mats = layers[1]
        for w, b in mats[:-1]:
            h = np.maximum(h @ w + b, 0.0)
        w, b = mats[-1]
        z = h @ w + b
        z = np.exp(z - z.max())
        return z / z.sum()


NOISE_SHAPES = ("isotropic", "class")


def class_factors(Z: np.ndarray, y_idx: np.ndarray, reg: float) -> np.ndarray:
    """(classes, d, d) R_k with ``eps @ R_k`` ~ N(0, S_k + reg I), S_k class k's covariance:
    input noise shaped like the spread of each sample's own class (its subjects, sessions)."""
    out = []
    for k in np.unique(y_idx):
        zk = Z[y_idx == k] - Z[y_idx == k].mean(axis=0)
        cov = zk.T @ zk / max(1, len(zk) - 1) + reg * np.eye(Z.shape[1])
        out.append(np.linalg.cholesky(cov).T)
    return np.ascontiguousarray(np.array(out))


def _stratified_split(y_idx: np.ndarray, fraction: float, rng: np.random.Generator):
    """Indices (train, validation) holding out ``fraction`` of each class (never all of it)."""
    train, val = [], []
    for k in np.unique(y_idx):
        idx = rng.permutation(np.flatnonzero(y_idx == k))
        n_val = int(round(fraction * len(idx))) if len(idx) >= 3 else 0
        val.extend(idx[:n_val])
        train.extend(idx[n_val:])
    return np.sort(np.array(train, dtype=int)), np.sort(np.array(val, dtype=int))
