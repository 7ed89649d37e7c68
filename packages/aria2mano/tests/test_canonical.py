"""The canonical-hand file: contents, palm frame, round trip, integrity checks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from aria2mano.errors import InputError
from aria2mano.hand.canonical import load_canonical_hand, make_canonical_hand, save_canonical_hand
from aria2mano.hand.model_file import ManoModel


def test_round_trip(right: ManoModel, tmp_path: Path) -> None:
    beta = np.linspace(-1, 1, 10)
    hand = make_canonical_hand(right, beta)
    path = save_canonical_hand(hand, tmp_path / "hand.npz")
    back = load_canonical_hand(path)
    assert back.header == hand.header
    assert back.header["source"] == "surrogate"
    assert back.header["betas"] == beta.tolist()
    for k, v in hand.arrays.items():
        np.testing.assert_array_equal(back.arrays[k], v)
    assert "posedirs" not in back.arrays  # the surrogate's pose blend shapes are zero
    # Baked on a nanometre grid (BAKED_DECIMALS): within half of it of the model's shape.
    np.testing.assert_allclose(
        back.arrays["rest_vertices"], right.v_template + right.shapedirs @ beta, rtol=0, atol=0.5e-9 + 1e-15
    )
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


@pytest.mark.parametrize("side", ["right", "left"])
def test_palm_frame(request: pytest.FixtureRequest, side: str) -> None:
    model: ManoModel = request.getfixturevalue(side)
    a = make_canonical_hand(model, np.zeros(10)).arrays
    axes, j = a["palm_axes"], a["rest_joints"]
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=3e-9)  # axes baked to 1e-9
    assert np.linalg.det(axes) == pytest.approx(1.0)
    x, y, z = axes.T
    assert z @ (j[4] - j[0]) > 0.09  # toward the fingers
    assert x[1] < -0.9  # out of the palm (-y)
    thumb_side = (j[13] - a["palm_origin"]) @ y
    assert thumb_side > 0 if side == "right" else thumb_side < 0


def test_rejects_tampering_and_versions(right: ManoModel, tmp_path: Path) -> None:
    hand = make_canonical_hand(right, np.zeros(10))
    path = save_canonical_hand(hand, tmp_path / "hand.npz")
    arrays = dict(np.load(path))
    arrays["rest_joints"] = arrays["rest_joints"] + 1e-3
    np.savez(tmp_path / "tampered.npz", **arrays)
    with pytest.raises(InputError, match="checksum mismatch"):
        load_canonical_hand(tmp_path / "tampered.npz")
    header = json.loads(str(arrays["header"])) | {"version": 99}
    arrays = dict(np.load(path)) | {"header": np.array(json.dumps(header))}
    np.savez(tmp_path / "future.npz", **arrays)
    with pytest.raises(InputError, match="version 99"):
        load_canonical_hand(tmp_path / "future.npz")
    with pytest.raises(InputError, match="not a readable"):
        load_canonical_hand(tmp_path / "missing.npz")


@pytest.mark.parametrize(
    "beta,match",
    [
        (np.zeros(9), "expected 10"),
        (np.full(10, np.nan), "NaN"),
        (np.r_[1000.0, np.zeros(9)], "gives a hand 9[0-9.]+ cm from wrist to middle tip, expected 10-30 cm"),
        (np.r_[-30.0, np.zeros(9)], "expected 10-30 cm"),
    ],
)
def test_bad_beta(right: ManoModel, beta: np.ndarray, match: str) -> None:
    with pytest.raises(InputError, match=match):
        make_canonical_hand(right, beta)


def test_the_same_hand_on_every_blas_kernel(tmp_path: Path) -> None:
    """``hand export`` under OpenBLAS's CPU kernels (whose matrix products differ in the last
    bits: the joints of this beta do) writes the same arrays and checksum: a hand baked on one
    machine is the hand of grasps recovered on another.

    A kernel whose instructions this CPU lacks dies with SIGILL (the AVX-512 ``SkylakeX`` on a
    CPU without it, on some OpenBLAS builds); it is left out, and at least two must run."""
    import os
    import signal
    import subprocess
    import sys

    exe = Path(sys.executable).parent / "aria2mano"
    beta = ",".join(f"{b:.2f}" for b in np.linspace(-1, 1, 10))
    files, unsupported = [], []
    for kernel in ("Prescott", "Haswell", "SkylakeX"):
        out = tmp_path / f"{kernel}.npz"
        env = {"PATH": os.environ["PATH"], "OPENBLAS_CORETYPE": kernel}
        run = subprocess.run([str(exe), "hand", "export", "--beta", beta, "-o", str(out)], env=env)
        if run.returncode == -signal.SIGILL:
            unsupported.append(kernel)
            continue
        assert run.returncode == 0, f"hand export under {kernel} exited {run.returncode}"
        files.append(load_canonical_hand(out))
    if len(files) < 2:
        pytest.skip(f"this CPU runs fewer than two OpenBLAS kernels (not: {', '.join(unsupported)})")
    assert len({h.checksum for h in files}) == 1
    for name, array in files[0].arrays.items():
        assert all(np.array_equal(array, h.arrays[name]) for h in files[1:]), name


def test_a_persons_range_of_betas_is_accepted(right: ManoModel) -> None:
    for first in (-3.0, 0.0, 3.0):  # 15.8, 18.6 and 21.4 cm on the surrogate
        make_canonical_hand(right, np.r_[first, np.zeros(9)])
