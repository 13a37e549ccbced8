"""Trained classifiers on disk: ``manifest.json`` + ``params.npz`` (+ ``mlp.pt``), never pickle.

The manifest records the feature spec, layout, classes, hyperparameters, library versions,
the training-data hash, evaluation metrics, and the SHA-256 and array shapes of every
parameter file. :func:`load_model` checks all of it and refuses anything that does not fit
with a :class:`~graspsim.errors.ModelStoreError` naming the file and field.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.assets import resolve
from graspsim.classify.features import FeatureSpec
from graspsim.classify.gmm import COVARIANCE_TYPES, GMMGraspClassifier
from graspsim.errors import GraspSimError, ModelStoreError
from graspsim.safety import atomic_output

FORMAT = "graspsim-classifier"
FORMAT_VERSION = 1
MANIFEST = "manifest.json"
PARAMS = "params.npz"
WEIGHTS = "mlp.pt"
MODEL_TYPES = ("gmm", "mlp")
REQUIRED = {
    "format": str, "format_version": int, "name": str, "model_type": str, "classes": list,
    "feature_spec": dict, "layout": str, "n_features": int, "hyperparameters": dict,
    "files": dict, "training_data": dict, "metrics": dict, "versions": dict,
}


@dataclass(frozen=True)
class StoredModel:
    """A loaded classifier with the feature spec it expects and its manifest."""

    classifier: object
    spec: FeatureSpec
    manifest: dict
    path: Path

    @property
    def classes(self) -> tuple[str, ...]:
        return tuple(str(c) for c in self.classifier.classes_)


def library_versions() -> dict:
    """Versions of the libraries a model was trained with."""
    import scipy
    import sklearn

    from graspsim import __version__

    out = {"graspsim": __version__, "python": platform.python_version(),
           "numpy": np.__version__, "scipy": scipy.__version__, "scikit-learn": sklearn.__version__}
    try:
        import torch

        out["torch"] = torch.__version__
    except ModuleNotFoundError:
        pass
    return out


def _json_safe(params: dict) -> dict:
    out = {}
    for k, v in params.items():
        if isinstance(v, tuple):
            v = list(v)
        if isinstance(v, (np.integer, np.floating)):
            v = v.item()
        out[k] = v if isinstance(v, (str, int, float, bool, list, type(None))) else None
    return out


def _write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """An .npz with fixed timestamps so the same parameters give the same bytes."""
    with atomic_output(path) as tmp, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(arrays):
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(arrays[name]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, buf.getvalue())


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def gmm_arrays(clf: GMMGraspClassifier) -> dict[str, np.ndarray]:
    """The fitted GMM as named arrays."""
    arrays = {
        "scaler_mean": clf.scaler_mean_, "scaler_scale": clf.scaler_scale_,
        "class_log_prior": clf.class_log_prior_,
        "n_components": np.asarray(clf.n_components_, dtype=np.int64),
    }
    for c, gm in enumerate(clf.mixtures_):
        arrays[f"class{c}.weights"] = gm.weights_
        arrays[f"class{c}.means"] = gm.means_
        arrays[f"class{c}.covariances"] = gm.covariances_
    return {k: np.asarray(v) for k, v in arrays.items()}


def save_model(
    directory: str | os.PathLike,
    classifier,
    spec: FeatureSpec,
    training_data: dict,
    metrics: dict | None = None,
    layout: str = "custom",
    name: str | None = None,
) -> Path:
    """Write a fitted GMM or MLP classifier as manifest + arrays; returns the directory."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    model_type = "mlp" if type(classifier).__name__ == "MLPGraspClassifier" else "gmm"
    files: dict[str, dict] = {}
    if model_type == "gmm":
        arrays = gmm_arrays(classifier)
    else:
        import torch

        arrays = {"scaler_mean": classifier.scaler_mean_, "scaler_scale": classifier.scaler_scale_}
        state = {k: v.detach().clone() for k, v in classifier.network_.state_dict().items()}
        with atomic_output(directory / WEIGHTS) as tmp:
            torch.save(state, tmp)
        files[WEIGHTS] = {"sha256": _sha256(directory / WEIGHTS),
                          "tensors": {k: list(v.shape) for k, v in state.items()}}
    _write_npz(directory / PARAMS, arrays)
    files[PARAMS] = {
        "sha256": _sha256(directory / PARAMS),
        "arrays": {k: {"shape": list(v.shape), "dtype": str(v.dtype)} for k, v in arrays.items()},
    }
    if model_type == "gmm":
        stale = directory / WEIGHTS
        if stale.exists():
            stale.unlink()
    manifest = {
        "format": FORMAT, "format_version": FORMAT_VERSION,
        "name": name or directory.resolve().name, "model_type": model_type,
        "classes": [str(c) for c in classifier.classes_],
        "feature_spec": spec.to_dict(), "layout": layout, "n_features": spec.n_features,
        "hyperparameters": _json_safe(classifier.get_params()),
        "files": files, "training_data": training_data, "metrics": metrics or {},
        "versions": library_versions(),
    }
    manifest["model_sha256"] = model_digest(json.loads(json.dumps(manifest)))
    with atomic_output(directory / MANIFEST) as tmp:
        tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return directory


#: Manifest fields that decide what the model predicts: covered by ``model_sha256``.
DIGESTED = ("model_type", "classes", "feature_spec", "n_features", "layout", "hyperparameters",
            "files")


def model_digest(manifest: dict) -> str:
    """SHA-256 of the manifest fields that decide predictions (class names, feature spec,
    hyperparameters, parameter-file hashes), so renaming a class or editing the spec shows."""
    core = {k: manifest.get(k) for k in DIGESTED}
    return hashlib.sha256(json.dumps(core, sort_keys=True).encode()).hexdigest()


# -- loading -------------------------------------------------------------------------------
def _fail(path: Path, field: str | None, message: str) -> ModelStoreError:
    where = f"{path}: {field}" if field else str(path)
    return ModelStoreError(f"{where}: {message}")


def read_manifest(path: Path) -> dict:
    """Parse and schema-check a manifest.json."""
    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(path, None, f"cannot read manifest ({exc})") from None
    except json.JSONDecodeError as exc:
        raise _fail(path, f"line {exc.lineno}", f"not valid JSON ({exc.msg})") from None
    if not isinstance(manifest, dict):
        raise _fail(path, None, "manifest must be a JSON object")
    for key, typ in REQUIRED.items():
        if key not in manifest:
            raise _fail(path, key, "missing")
        if not isinstance(manifest[key], typ) or (typ is int and isinstance(manifest[key], bool)):
            raise _fail(path, key, f"expected {typ.__name__}, got {type(manifest[key]).__name__}")
    if manifest["format"] != FORMAT:
        raise _fail(path, "format", f"expected {FORMAT!r}, got {manifest['format']!r}")
    if manifest["format_version"] != FORMAT_VERSION:
        raise _fail(path, "format_version",
                    f"unsupported version {manifest['format_version']} (this graspsim reads "
                    f"{FORMAT_VERSION})")
    if manifest["model_type"] not in MODEL_TYPES:
        raise _fail(path, "model_type", f"expected one of {MODEL_TYPES}")
    classes = manifest["classes"]
    if len(classes) < 2 or not all(isinstance(c, str) and c for c in classes):
        raise _fail(path, "classes", "expected at least two non-empty class names")
    if len(set(classes)) != len(classes) or classes != sorted(classes):
        raise _fail(path, "classes", "class names must be unique and sorted")
    try:
        spec = FeatureSpec.from_dict(manifest["feature_spec"], source=f"{path}: feature_spec")
    except GraspSimError as exc:
        raise ModelStoreError(str(exc)) from None
    if manifest["n_features"] != spec.n_features:
        raise _fail(path, "n_features", f"{manifest['n_features']} but the feature spec has "
                    f"{spec.n_features} channels")
    manifest["_spec"] = spec
    return manifest


def _check_digest(path: Path, manifest: dict) -> None:
    digest = manifest.get("model_sha256")
    if not isinstance(digest, str):
        raise _fail(path, "model_sha256", "missing (retrain the classifier with this graspsim)")
    if digest != model_digest(manifest):
        raise _fail(path, "model_sha256", "does not match the manifest's classes, feature spec, "
                    "hyperparameters or files (edited after training?)")


def _check_file(directory: Path, manifest: dict, fname: str, mpath: Path) -> Path:
    entry = manifest["files"].get(fname)
    if not isinstance(entry, dict) or not isinstance(entry.get("sha256"), str):
        raise _fail(mpath, f"files.{fname}", "missing or without sha256")
    fpath = directory / fname
    if not fpath.is_file():
        raise _fail(fpath, None, "parameter file missing")
    if _sha256(fpath) != entry["sha256"]:
        raise _fail(fpath, None, "SHA-256 does not match the manifest (file changed or corrupt)")
    return fpath


def _load_arrays(fpath: Path, entry: dict, mpath: Path) -> dict[str, np.ndarray]:
    declared = entry.get("arrays")
    if not isinstance(declared, dict):
        raise _fail(mpath, f"files.{PARAMS}.arrays", "missing")
    try:
        with np.load(fpath, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except Exception as exc:  # zip/format errors, object arrays refused by allow_pickle=False
        raise _fail(fpath, None, f"not a readable numeric .npz ({exc})") from None
    if set(arrays) != set(declared):
        raise _fail(fpath, None, f"arrays {sorted(arrays)} differ from the manifest's "
                    f"{sorted(declared)}")
    for k, a in arrays.items():
        d = declared[k]
        if not isinstance(d, dict) or list(a.shape) != d.get("shape") or str(a.dtype) != d.get(
            "dtype"
        ):
            raise _fail(fpath, k, f"shape/dtype {list(a.shape)}/{a.dtype} differ from manifest")
        if a.dtype.kind not in "fi":
            raise _fail(fpath, k, f"expected a numeric array, got dtype {a.dtype}")
        if not np.all(np.isfinite(a)):
            raise _fail(fpath, k, "contains NaN or infinity")
    return arrays


def load_model(name_or_path: str | os.PathLike) -> StoredModel:
    """Load and validate a stored classifier (a name in classifiers/ or a folder)."""
    mpath = resolve("classifiers", name_or_path, MANIFEST)
    if mpath.name != MANIFEST:
        raise _fail(mpath, None, f"expected a classifier folder holding {MANIFEST}")
    directory = mpath.parent
    manifest = read_manifest(mpath)
    spec = manifest.pop("_spec")
    fpath = _check_file(directory, manifest, PARAMS, mpath)
    arrays = _load_arrays(fpath, manifest["files"][PARAMS], mpath)
    d, classes = spec.n_features, np.array(manifest["classes"])
    for k in ("scaler_mean", "scaler_scale"):
        if k not in arrays or arrays[k].shape != (d,):
            raise _fail(fpath, k, f"expected shape ({d},)")
    if np.any(arrays["scaler_scale"] <= 0):
        raise _fail(fpath, "scaler_scale", "must be positive")
    if manifest["model_type"] == "gmm":
        clf = _rebuild_gmm(arrays, manifest, classes, fpath, mpath)
    else:
        clf = _rebuild_mlp(directory, arrays, manifest, classes, mpath)
    mean, scale = arrays["scaler_mean"], arrays["scaler_scale"]
    probe = np.vstack([mean, mean + scale, mean + 1.0])  # the centre, 1 sd, 1 unit away
    with np.errstate(all="ignore"):
        p = np.asarray(clf.predict_proba(probe), dtype=float)
    if not np.all(np.isfinite(p)):
        raise _fail(fpath, None, "the model gives NaN probabilities for ordinary features "
                    "(degenerate scaler or parameters)")
    _check_digest(mpath, manifest)  # last, so a specific problem above is named first
    return StoredModel(clf, spec, manifest, directory)


def _rebuild_gmm(arrays, manifest, classes, fpath: Path, mpath: Path) -> GMMGraspClassifier:
    from sklearn.mixture import GaussianMixture

    hp = manifest["hyperparameters"]
    try:
        clf = GMMGraspClassifier(**hp)
        clf._check_params()
    except (TypeError, ValueError) as exc:
        raise _fail(mpath, "hyperparameters", str(exc)) from None
    ct, d, n_cls = clf.covariance_type, manifest["n_features"], len(classes)
    if ct not in COVARIANCE_TYPES:
        raise _fail(mpath, "hyperparameters.covariance_type", f"expected one of {COVARIANCE_TYPES}")
    lp = arrays.get("class_log_prior")
    nc = arrays.get("n_components")
    if lp is None or lp.shape != (n_cls,) or abs(np.exp(lp).sum() - 1) > 1e-6:
        raise _fail(fpath, "class_log_prior", f"expected {n_cls} log priors summing to one")
    if nc is None or nc.shape != (n_cls,) or nc.dtype.kind != "i" or np.any(nc < 1):
        raise _fail(fpath, "n_components", f"expected {n_cls} positive integers")
    mixtures = []
    for c in range(n_cls):
        k = int(nc[c])
        try:
            w, mu, cov = (arrays[f"class{c}.{n}"] for n in ("weights", "means", "covariances"))
        except KeyError as exc:
            raise _fail(fpath, exc.args[0], "missing") from None
        want = {"full": (k, d, d), "tied": (d, d), "diag": (k, d), "spherical": (k,)}[ct]
        if w.shape != (k,) or mu.shape != (k, d) or cov.shape != want:
            raise _fail(fpath, f"class{c}", f"shapes do not fit {k} {ct} components in {d}-D")
        if np.any(w <= 0) or abs(w.sum() - 1) > 1e-6:
            raise _fail(fpath, f"class{c}.weights", "must be positive and sum to one")
        gm = GaussianMixture(n_components=k, covariance_type=ct)
        gm.weights_, gm.means_, gm.covariances_ = w, mu, cov
        try:
            gm.precisions_cholesky_ = _precision_cholesky(cov, ct)
        except np.linalg.LinAlgError:
            raise _fail(fpath, f"class{c}.covariances", "not positive definite") from None
        pc = gm.precisions_cholesky_
        if ct == "full":
            gm.precisions_ = np.einsum("kij,klj->kil", pc, pc)
        elif ct == "tied":
            gm.precisions_ = pc @ pc.T
        else:
            gm.precisions_ = pc**2
        gm.converged_, gm.n_iter_, gm.lower_bound_, gm.n_features_in_ = True, 1, -np.inf, d
        mixtures.append(gm)
    clf.classes_ = classes
    clf.n_features_in_ = d
    clf.scaler_mean_, clf.scaler_scale_ = arrays["scaler_mean"], arrays["scaler_scale"]
    clf.class_log_prior_ = lp
    clf.mixtures_ = mixtures
    clf.n_components_ = nc
    clf.n_iter_ = np.ones(n_cls, dtype=int)
    clf._build_scorer()
    return clf


def _precision_cholesky(cov: np.ndarray, ct: str) -> np.ndarray:
    """sklearn's precisions_cholesky_ from covariances (raises LinAlgError if not PD)."""
    from scipy.linalg import solve_triangular

    def one(c):
        chol = np.linalg.cholesky(c)
        return solve_triangular(chol, np.eye(len(c)), lower=True).T

    if ct == "full":
        return np.stack([one(c) for c in cov])
    if ct == "tied":
        return one(cov)
    if np.any(cov <= 0):
        raise np.linalg.LinAlgError("non-positive variance")
    return 1.0 / np.sqrt(cov)


def _rebuild_mlp(directory: Path, arrays, manifest, classes, mpath: Path):
    try:
        import torch

        from graspsim.classify.mlp import MLPGraspClassifier, build_network
    except ModuleNotFoundError as exc:
        raise ModelStoreError(f"{mpath}: an MLP model needs torch (pip install "
                              f"'graspsim[mlp]'): {exc}") from None
    hp = manifest["hyperparameters"]
    try:
        clf = MLPGraspClassifier(**hp)
        hidden = tuple(int(h) for h in clf.hidden)
        net = build_network(manifest["n_features"], hidden, len(classes), float(clf.dropout))
    except (TypeError, ValueError) as exc:
        raise _fail(mpath, "hyperparameters", str(exc)) from None
    wpath = _check_file(directory, manifest, WEIGHTS, mpath)
    try:
        state = torch.load(wpath, map_location="cpu", weights_only=True)
    except Exception as exc:  # weights_only refuses anything but tensors and containers
        # torch's own message is several lines of advice about weights_only=False: never shown
        raise _fail(wpath, None, "not a plain tensor state_dict (refused by torch's "
                    f"weights_only loader: {type(exc).__name__})") from None
    expected = net.state_dict()
    if not isinstance(state, dict) or set(state) != set(expected):
        raise _fail(wpath, None, f"tensors {sorted(state) if isinstance(state, dict) else state!r}"
                    f" do not fit the network {sorted(expected)}")
    for k, v in state.items():
        if not isinstance(v, torch.Tensor) or v.shape != expected[k].shape:
            raise _fail(wpath, k, f"expected a tensor of shape {list(expected[k].shape)}")
        if not torch.isfinite(v).all():
            raise _fail(wpath, k, "contains NaN or infinity")
    net.load_state_dict({k: v.to(torch.float64) for k, v in state.items()})
    net.eval()
    clf.classes_ = classes
    clf.n_features_in_ = manifest["n_features"]
    clf.scaler_mean_, clf.scaler_scale_ = arrays["scaler_mean"], arrays["scaler_scale"]
    clf.network_ = net
    clf.n_iter_ = 0
    return clf
