"""Evaluation protocols: seed 002's 20 train / 10 test per class, leave-one-subject-out, k-fold.

Every split of a protocol is trained from scratch; predictions over all test folds are pooled
into one confusion matrix, from which accuracy and per-class precision/recall follow.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
from sklearn.model_selection import StratifiedKFold

from graspsim.errors import GraspSimError

PROTOCOLS = ("seed002", "loso", "kfold")


@dataclass
class EvalResult:
    """Pooled confusion matrix (rows true, columns predicted) over every test fold."""

    classes: tuple[str, ...]
    confusion: np.ndarray
    split_accuracies: list[float] = field(default_factory=list)
    protocol: str = ""

    @property
    def accuracy(self) -> float:
        return float(np.trace(self.confusion) / max(1, self.confusion.sum()))

    def per_class(self) -> dict[str, dict[str, float]]:
        """Precision, recall and support per class."""
        cm = self.confusion
        out = {}
        for i, c in enumerate(self.classes):
            col, row = cm[:, i].sum(), cm[i].sum()
            out[c] = {
                "precision": float(cm[i, i] / col) if col else 0.0,
                "recall": float(cm[i, i] / row) if row else 0.0,
                "support": int(row),
            }
        return out

    def to_json(self) -> dict:
        """{"accuracy", "per_class", "confusion"} (confusion as labelled rows)."""
        return {
            "accuracy": self.accuracy,
            "per_class": self.per_class(),
            "confusion": {"classes": list(self.classes), "matrix": self.confusion.tolist()},
        }

    def table(self) -> str:
        """Human-readable report."""
        w = max(9, *(len(c) for c in self.classes))
        sa = np.array(self.split_accuracies)
        lines = [f"protocol {self.protocol}: accuracy {100 * self.accuracy:.1f} % over "
                 f"{len(sa)} split(s) (split mean {100 * sa.mean():.1f} ± {100 * sa.std():.1f} %)",
                 "", f"{'class':<{w}}  precision  recall  support"]
        for c, m in self.per_class().items():
            lines.append(f"{c:<{w}}  {m['precision']:9.3f}  {m['recall']:6.3f}  {m['support']:7d}")
        lines += ["", "confusion (rows true, columns predicted):",
                  " " * w + "  " + " ".join(f"{c[:8]:>8}" for c in self.classes)]
        for c, row in zip(self.classes, self.confusion, strict=True):
            lines.append(f"{c:<{w}}  " + " ".join(f"{v:8d}" for v in row))
        return "\n".join(lines)


def seed002_splits(y: np.ndarray, rng: np.random.Generator, n_train: int = 20, n_test: int = 10,
                   repeats: int = 10) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Random per-class draws of ``n_train`` training and ``n_test`` test samples (seed 002)."""
    classes = np.unique(y)
    for c in classes:
        if np.sum(y == c) < n_train + n_test:
            raise GraspSimError(f"protocol seed002 needs {n_train + n_test} samples of class "
                                f"{c!r}, found {int(np.sum(y == c))}")
    for _ in range(repeats):
        train, test = [], []
        for c in classes:
            idx = rng.permutation(np.flatnonzero(y == c))
            train.extend(idx[:n_train])
            test.extend(idx[n_train : n_train + n_test])
        yield np.sort(np.array(train)), np.sort(np.array(test))


def loso_splits(groups: np.ndarray) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Leave one subject out: each subject in turn is the test set."""
    subjects = np.unique(groups)
    if len(subjects) < 2:
        raise GraspSimError(f"protocol loso needs at least two subjects, found {list(subjects)}")
    for s in subjects:
        yield np.flatnonzero(groups != s), np.flatnonzero(groups == s)


def kfold_splits(y: np.ndarray, rng: np.random.Generator, folds: int = 5,
                 repeats: int = 1) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Stratified k-fold, reshuffled for each repeat."""
    if folds < 2 or np.bincount(np.unique(y, return_inverse=True)[1]).min() < folds:
        raise GraspSimError(f"protocol kfold needs folds >= 2 and at least {folds} samples "
                            "per class")
    for _ in range(repeats):
        skf = StratifiedKFold(folds, shuffle=True, random_state=int(rng.integers(2**31 - 1)))
        yield from skf.split(np.zeros(len(y)), y)


def splits_for(protocol: str, y, groups, rng: np.random.Generator, folds: int = 5,
               repeats: int | None = None):
    """The splits of a named protocol."""
    if protocol == "seed002":
        return list(seed002_splits(y, rng, repeats=repeats or 10))
    if protocol == "loso":
        return list(loso_splits(groups))
    if protocol == "kfold":
        return list(kfold_splits(y, rng, folds=folds, repeats=repeats or 1))
    raise GraspSimError(f"unknown protocol {protocol!r} (known: {', '.join(PROTOCOLS)})")


def check_class_counts(y: np.ndarray, minimum: int, where: str = "the training set",
                       hint: str = "more recordings of it") -> None:
    """Refuse a training set where a class has fewer than ``minimum`` samples (named)."""
    names, counts = np.unique(np.asarray(y).astype(str), return_counts=True)
    if len(counts) and counts.min() < minimum:
        c = str(names[int(np.argmin(counts))])
        raise GraspSimError(f"{where}: class {c!r} has {int(counts.min())} sample(s), fewer "
                            f"than the {minimum} the classifier needs ({hint})")


def evaluate(make_model: Callable[[int], object], X: np.ndarray, y: np.ndarray, splits,
             protocol: str = "", min_per_class: int = 1) -> EvalResult:
    """Train ``make_model(split_index)`` on each split's train part and pool the test results.

    A split whose training part has a class with fewer than ``min_per_class`` samples (or
    none) is refused with a message naming the split and the class.
    """
    classes = tuple(str(c) for c in np.unique(y))
    index = {c: i for i, c in enumerate(classes)}
    cm = np.zeros((len(classes), len(classes)), dtype=int)
    accs = []
    for i, (train, test) in enumerate(splits):
        present = set(np.asarray(y[train]).astype(str))
        missing = [c for c in classes if c not in present]
        if missing:
            raise GraspSimError(f"{protocol or 'evaluation'} split {i + 1}: no training sample "
                                f"of class {missing[0]!r} (use fewer folds or more recordings)")
        check_class_counts(y[train], min_per_class, f"{protocol or 'evaluation'} split {i + 1}",
                           "use fewer folds or more recordings")
        model = make_model(i).fit(X[train], y[train])
        pred = model.predict(X[test])
        for t, p in zip(y[test], pred, strict=True):
            cm[index[str(t)], index[str(p)]] += 1
        accs.append(float(np.mean(pred == y[test])))
    return EvalResult(classes, cm, accs, protocol)


def plot_confusion(result: EvalResult, path, title: str | None = None) -> None:
    """Write the confusion matrix as a PNG (row-normalised colours, counts in the cells)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cm = result.confusion
    norm = cm / np.maximum(1, cm.sum(axis=1, keepdims=True))
    n = len(result.classes)
    fig, ax = plt.subplots(figsize=(1.2 * n + 2, 1.1 * n + 1.5))
    ax.imshow(norm, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(n), result.classes, rotation=45, ha="right")
    ax.set_yticks(range(n), result.classes)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    for i in range(n):
        for j in range(n):
            ax.text(j, i, str(cm[i, j]), ha="center", va="center",
                    color="white" if norm[i, j] > 0.5 else "black")
    ax.set_title(title or f"{result.protocol}: accuracy {100 * result.accuracy:.1f} %")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def nearest_class_mean(seed: int = 0):
    """The sanity baseline: nearest class mean on standardised features."""
    from sklearn.neighbors import NearestCentroid
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    return make_pipeline(StandardScaler(), NearestCentroid())
