"""Reading MANO model files: the licensed pickles (without chumpy) and the shipped surrogate.

The official ``MANO_RIGHT.pkl`` / ``MANO_LEFT.pkl`` store ``shapedirs`` as a chumpy object and
``J_regressor`` as a scipy sparse matrix. chumpy no longer imports on current Python/numpy, so
the unpickler below substitutes small stand-in classes for chumpy's and evaluates them to plain
arrays. Nothing from chumpy is needed at run time.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickle
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np

from aria2mano.errors import InputError
from aria2mano.hand.landmarks import MANO_PARENTS

Side = Literal["right", "left"]
MANO_DIR_ENV = "MANO_DIR"
OFFICIAL_FILES: dict[str, str] = {"right": "MANO_RIGHT.pkl", "left": "MANO_LEFT.pkl"}
SURROGATE_FILES: dict[str, str] = {
    "right": "SURROGATE_MANO_RIGHT.pkl",
    "left": "SURROGATE_MANO_LEFT.pkl",
}
NUM_VERTS, NUM_FACES, NUM_JOINTS, NUM_BETAS = 778, 1538, 16, 10


@dataclass(frozen=True)
class ManoModel:
    """A MANO hand model as plain float64 numpy arrays (metres, MANO model frame).

    Attributes follow the pickle keys: ``v_template`` (778, 3), ``shapedirs`` (778, 3, 10),
    ``posedirs`` (778, 3, 135), ``J_regressor`` (16, 778) dense, ``weights`` (778, 16),
    ``parents`` (16,) with -1 at the root, ``faces`` (1538, 3) int64, ``hands_components``
    (45, 45) one component per row, ``hands_mean`` (45,) axis-angle.
    """

    side: Side
    source: Literal["mano", "surrogate"]
    path: Path
    sha256: str
    v_template: np.ndarray
    shapedirs: np.ndarray
    posedirs: np.ndarray
    J_regressor: np.ndarray
    weights: np.ndarray
    parents: np.ndarray
    faces: np.ndarray
    hands_components: np.ndarray
    hands_mean: np.ndarray

    @property
    def has_pose_blendshapes(self) -> bool:
        return bool(np.any(self.posedirs != 0.0))

    def rest_joints(self, betas: np.ndarray | None = None) -> np.ndarray:
        """(16, 3) joints of the shaped template at zero pose, metres."""
        v = self.v_template if betas is None else self.v_template + self.shapedirs @ betas
        return self.J_regressor @ v


# --- chumpy stand-ins -------------------------------------------------------------------------


class _ChumpyObject:
    """Holds the pickled ``__dict__`` of a chumpy node; evaluated by :func:`_evaluate`."""

    chumpy_name = ""

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)


def _stand_in(name: str) -> type[_ChumpyObject]:
    return type(f"ChumpyStandIn_{name}", (_ChumpyObject,), {"chumpy_name": name})


def _evaluate(obj: Any, key: str) -> Any:
    """Turn chumpy nodes into ndarrays (``Ch`` holds ``x``; ``Select`` gathers a ravelled view)."""
    if not isinstance(obj, _ChumpyObject):
        return obj
    state = obj.__dict__
    if obj.chumpy_name == "Ch":
        return np.asarray(state["x"], dtype=np.float64)
    if obj.chumpy_name == "Select":
        base = np.asarray(_evaluate(state["a"], key)).ravel()
        return base[np.asarray(state["idxs"])].reshape(state["preferred_shape"])
    if obj.chumpy_name == "Reshape":
        return np.asarray(_evaluate(state["a"], key)).reshape(state["newshape"])
    raise InputError(f"{key}: unsupported chumpy node {obj.chumpy_name!r} in the MANO pickle")


class _ManoUnpickler(pickle.Unpickler):
    """Unpickler that maps chumpy classes to stand-ins and allows only data-like globals."""

    _NUMPY_NAMES = {"_reconstruct", "ndarray", "dtype", "scalar", "matrix"}
    _ALLOWED_GLOBALS = {
        ("copy_reg", "_reconstructor"),
        ("copyreg", "_reconstructor"),
        ("_codecs", "encode"),
        ("__builtin__", "object"),
        ("builtins", "object"),
        ("__builtin__", "set"),
        ("builtins", "set"),
        ("builtins", "frozenset"),
        ("builtins", "bytearray"),
    }

    def find_class(self, module: str, name: str) -> Any:
        if module.startswith("chumpy"):
            return _stand_in(name)
        numpy_data = module.split(".")[0] == "numpy" and name in self._NUMPY_NAMES
        sparse = module.startswith("scipy.sparse") and name.endswith(("_matrix", "_array"))
        if numpy_data or sparse or (module, name) in self._ALLOWED_GLOBALS:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"global {module}.{name} is not allowed in a MANO model file")


# --- loading ----------------------------------------------------------------------------------


def surrogate_path(side: Side) -> Path:
    """Path of the open surrogate hand shipped with the package."""
    return Path(str(resources.files("aria2mano") / "data" / SURROGATE_FILES[side]))


def resolve_model_path(side: Side, mano_dir: str | os.PathLike[str] | None) -> Path | None:
    """The official model file named by ``mano_dir`` or ``$MANO_DIR``, or None for the surrogate.

    Raises :class:`InputError` when a folder is named but does not hold the expected file.
    """
    folder = mano_dir if mano_dir is not None else os.environ.get(MANO_DIR_ENV) or None
    if folder is None:
        return None
    folder = Path(folder)
    origin, param = ("mano_dir", "mano_dir") if mano_dir is not None else (f"${MANO_DIR_ENV}", None)
    if not folder.is_dir():
        raise InputError(
            f"{origin} {folder}: not a folder (expected one holding MANO_RIGHT.pkl)", param=param
        )
    path = folder / OFFICIAL_FILES[side]
    if not path.is_file():
        raise InputError(f"{origin} {folder}: missing {OFFICIAL_FILES[side]}", param=param)
    return path


def load_mano(side: Side = "right", mano_dir: str | os.PathLike[str] | None = None) -> ManoModel:
    """Load the official model from ``mano_dir`` / ``$MANO_DIR`` if given, else the surrogate."""
    if side not in OFFICIAL_FILES:
        raise InputError(f"side: expected 'right' or 'left', got {side!r}")
    path = resolve_model_path(side, mano_dir)
    if path is None:
        return load_mano_file(surrogate_path(side), side=side, source="surrogate")
    return load_mano_file(path, side=side, source="mano")


def load_mano_file(
    path: str | os.PathLike[str],
    side: Side = "right",
    source: Literal["mano", "surrogate"] = "mano",
) -> ManoModel:
    """Read one MANO-schema pickle and check every array's shape."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{path}: cannot read MANO model file ({exc.strerror})") from None
    try:
        data = _ManoUnpickler(io.BytesIO(raw), encoding="latin1").load()
    except Exception as exc:  # any unpickling failure means "not a MANO pickle"
        raise InputError(f"{path}: not a MANO model pickle ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a dict of MANO arrays, got {type(data).__name__}")

    def get(key: str, shape: tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
        if key not in data:
            raise InputError(f"{path}: missing key {key!r}")
        value = _evaluate(data[key], key)
        if hasattr(value, "toarray"):  # scipy sparse
            value = value.toarray()
        arr = np.asarray(value, dtype=dtype)
        if arr.shape != shape:
            raise InputError(f"{path}: {key} has shape {arr.shape}, expected {shape}")
        return arr

    v_template = get("v_template", (NUM_VERTS, 3))
    shapedirs = _shapedirs(data, path)
    kintree = get("kintree_table", (2, NUM_JOINTS), np.int64)
    parents = kintree[0].copy()
    parents[0] = -1  # stored as 2**32 - 1 in the official files
    if tuple(parents) != MANO_PARENTS:
        raise InputError(f"{path}: kintree_table parents {parents.tolist()} are not MANO's")
    weights = get("weights", (NUM_VERTS, NUM_JOINTS))
    return ManoModel(
        side=side,
        source=source,
        path=path,
        sha256=hashlib.sha256(raw).hexdigest(),
        v_template=v_template,
        shapedirs=shapedirs,
        posedirs=get("posedirs", (NUM_VERTS, 3, 135)),
        J_regressor=get("J_regressor", (NUM_JOINTS, NUM_VERTS)),
        weights=weights,
        parents=parents,
        faces=get("f", (NUM_FACES, 3), np.int64),
        hands_components=get("hands_components", (45, 45)),
        hands_mean=get("hands_mean", (45,)),
    )


def _shapedirs(data: dict[str, Any], path: Path) -> np.ndarray:
    """(778, 3, 10): some model files carry more shape components; MANO uses the first 10."""
    if "shapedirs" not in data:
        raise InputError(f"{path}: missing key 'shapedirs'")
    sd = np.asarray(_evaluate(data["shapedirs"], "shapedirs"), dtype=np.float64)
    if sd.ndim != 3 or sd.shape[:2] != (NUM_VERTS, 3) or sd.shape[2] < NUM_BETAS:
        raise InputError(f"{path}: shapedirs has shape {sd.shape}, expected (778, 3, >=10)")
    return np.ascontiguousarray(sd[:, :, :NUM_BETAS])
