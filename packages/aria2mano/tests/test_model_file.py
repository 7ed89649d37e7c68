"""Loading MANO-schema pickles: the surrogate, chumpy-era official files, and bad inputs."""

from __future__ import annotations

import importlib.util
import os
import pickle
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse

from aria2mano.errors import InputError
from aria2mano.hand.model_file import ManoModel, load_mano, load_mano_file, surrogate_path


def _fake_chumpy_modules() -> dict[str, types.ModuleType]:
    """Classes named like chumpy's, so that pickles reference chumpy.ch.Ch / reordering.Select."""
    ch = types.ModuleType("chumpy.ch")
    reordering = types.ModuleType("chumpy.reordering")

    class Ch:  # state layout of chumpy's Ch: the value lives in 'x'
        def __init__(self, x: np.ndarray) -> None:
            self.x = x
            self._dirty_vars = set()

    class Select:  # chumpy's Select: a.ravel()[idxs].reshape(preferred_shape)
        def __init__(self, a: Ch, idxs: np.ndarray, preferred_shape: tuple[int, ...]) -> None:
            self.a, self.idxs, self.preferred_shape = a, idxs, preferred_shape

    Ch.__module__, Ch.__qualname__ = "chumpy.ch", "Ch"
    Select.__module__, Select.__qualname__ = "chumpy.reordering", "Select"
    ch.Ch, reordering.Select = Ch, Select
    return {"chumpy": types.ModuleType("chumpy"), "chumpy.ch": ch, "chumpy.reordering": reordering}


def official_like_pickle(model: ManoModel, path: Path, protocol: int = 2) -> None:
    """Write ``model`` the way the licensed files store it (chumpy shapedirs, sparse J_regressor)."""
    fake = _fake_chumpy_modules()
    saved = {k: sys.modules.get(k) for k in fake}
    sys.modules.update(fake)
    try:
        # The official Select gathers a permuted, ravelled base array.
        flat = model.shapedirs.ravel()
        perm = np.random.default_rng(0).permutation(flat.size)
        base = np.empty_like(flat)
        base[perm] = flat
        shapedirs = fake["chumpy.reordering"].Select(fake["chumpy.ch"].Ch(base), perm, model.shapedirs.shape)
        data = {
            "v_template": model.v_template,
            "shapedirs": shapedirs,
            "posedirs": model.posedirs,
            "J_regressor": scipy.sparse.csc_matrix(model.J_regressor),
            "weights": model.weights,
            "kintree_table": np.vstack([np.r_[2**32 - 1, model.parents[1:]], np.arange(16)]),
            "f": model.faces.astype(np.uint32),
            "hands_components": model.hands_components,
            "hands_mean": model.hands_mean,
            "bs_type": "lrotmin",
            "bs_style": "lbs",
        }
        path.write_bytes(pickle.dumps(data, protocol=protocol))
    finally:
        for k, v in saved.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v


def test_surrogate_schema(right: ManoModel) -> None:
    assert right.source == "surrogate"
    assert right.v_template.shape == (778, 3)
    assert right.faces.shape == (1538, 3)
    assert right.shapedirs.shape == (778, 3, 10)
    assert right.posedirs.shape == (778, 3, 135)
    assert right.parents[0] == -1
    assert right.parents.tolist()[1:4] == [0, 1, 2]
    raw = pickle.loads(surrogate_path("right").read_bytes())  # plain numpy/scipy: loads as is
    assert scipy.sparse.issparse(raw["J_regressor"])


@pytest.mark.skipif(importlib.util.find_spec("chumpy") is not None, reason="chumpy is installed")
@pytest.mark.parametrize("protocol", [0, 2])
def test_loads_chumpy_pickle_without_chumpy(right: ManoModel, tmp_path: Path, protocol: int) -> None:
    path = tmp_path / "MANO_RIGHT.pkl"
    official_like_pickle(right, path, protocol)
    with pytest.raises(ModuleNotFoundError):
        pickle.loads(path.read_bytes(), encoding="latin1")  # the stock unpickler needs chumpy
    model = load_mano_file(path)
    np.testing.assert_array_equal(model.shapedirs, right.shapedirs)
    np.testing.assert_allclose(model.J_regressor, right.J_regressor, atol=0)
    assert model.parents.tolist() == right.parents.tolist()
    assert "chumpy" not in sys.modules


def test_mano_dir_and_env(right: ManoModel, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    official_like_pickle(right, tmp_path / "MANO_RIGHT.pkl")
    assert load_mano("right", tmp_path).source == "mano"
    monkeypatch.setenv("MANO_DIR", os.fspath(tmp_path))
    model = load_mano("right")
    assert model.source == "mano"
    assert model.path == tmp_path / "MANO_RIGHT.pkl"
    with pytest.raises(InputError, match=r"missing MANO_LEFT\.pkl"):
        load_mano("left")


@pytest.mark.parametrize(
    "setup,match",
    [
        (lambda d: None, "not a folder"),
        (lambda d: d.mkdir(), "missing MANO_RIGHT.pkl"),
        (lambda d: (d.mkdir(), (d / "MANO_RIGHT.pkl").write_bytes(b"not a pickle")), "not a MANO model"),
        (lambda d: (d.mkdir(), (d / "MANO_RIGHT.pkl").write_bytes(pickle.dumps([1, 2]))), "expected a dict"),
        (
            lambda d: (
                d.mkdir(),
                (d / "MANO_RIGHT.pkl").write_bytes(pickle.dumps({"v_template": np.zeros(3)})),
            ),
            "v_template has shape",
        ),
    ],
)
def test_bad_mano_dir(tmp_path: Path, setup, match: str) -> None:
    folder = tmp_path / "mano"
    setup(folder)
    with pytest.raises(InputError, match=match):
        load_mano("right", folder)


def test_rejects_code_in_pickle(tmp_path: Path) -> None:
    class Evil:
        def __reduce__(self):
            return (os.system, ("echo pwned",))

    path = tmp_path / "MANO_RIGHT.pkl"
    path.write_bytes(pickle.dumps({"v_template": Evil()}))
    with pytest.raises(InputError, match="not allowed"):
        load_mano_file(path)
