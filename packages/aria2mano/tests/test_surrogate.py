"""The open surrogate hand: MANO's topology, layout, proportions, skinning and shape space."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from aria2mano.hand.landmarks import FINGER_JOINTS, TIP_VERTEX_IDS
from aria2mano.hand.model_file import ManoModel, surrogate_path


def test_topology(right: ManoModel) -> None:
    f = right.faces
    assert f.min() == 0
    assert f.max() == 777
    assert len(np.unique(f)) == 778
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() == 2  # manifold
    assert (counts == 1).sum() == 16  # one open ring at the wrist, like MANO
    # Euler characteristic of a disc: V - E + F = 1.
    assert 778 - len(counts) + 1538 == 1


def test_outward_winding(right: ManoModel) -> None:
    """Signed volume of the mesh closed by a wrist fan is positive when normals point out."""
    v, f = right.v_template, right.faces
    tri = v[f]
    c = v.mean(0)
    signed = np.einsum("ij,ij->i", tri[:, 0] - c, np.cross(tri[:, 1] - c, tri[:, 2] - c)).sum() / 6
    assert signed > 2e-4  # m^3: an adult hand is ~400 cm^3


def test_mano_layout(right: ManoModel) -> None:
    j = right.rest_joints()
    wrist = j[0]
    for finger in ("index", "middle", "ring", "pinky"):
        mcp, pip, dip = (j[i] for i in FINGER_JOINTS[finger])
        assert mcp[0] > pip[0] > dip[0]  # fingers extend toward -x
        assert mcp[0] < wrist[0] - 0.07
    index, pinky, thumb = j[1], j[7], j[15]
    assert index[2] > j[4][2] > j[10][2] > pinky[2]  # index at +z, pinky at -z
    # thumb on the +z / +x side
    assert thumb[2] > index[2]
    assert j[13][0] > index[0]
    assert np.abs(j[:13, 1]).max() < 0.01  # finger joints near y = 0


def test_proportions_and_tips(right: ManoModel) -> None:
    v, j = right.v_template, right.rest_joints()
    length = np.linalg.norm(v[TIP_VERTEX_IDS[2]] - j[0])
    assert 0.18 <= length <= 0.19
    for tip_id, finger in zip(TIP_VERTEX_IDS, ("thumb", "index", "middle", "ring", "pinky"), strict=True):
        last = FINGER_JOINTS[finger][2]
        axis = v[tip_id] - j[last]
        axis /= np.linalg.norm(axis)
        bone = j[last] - j[FINGER_JOINTS[finger][1]]
        assert axis @ bone / np.linalg.norm(bone) > 0.9  # the tip continues the finger
        near = right.weights.argmax(1) == last
        # The tip vertex is the most distal point of its finger's last bone.
        assert ((v[near] - j[last]) @ axis).max() <= (v[tip_id] - j[last]) @ axis + 1e-9
        assert 0.012 < np.linalg.norm(v[tip_id] - j[last]) < 0.035


def test_skinning_and_regressor(right: ManoModel) -> None:
    w, reg = right.weights, right.J_regressor
    assert w.min() >= 0
    assert np.allclose(w.sum(1), 1.0)
    assert reg.min() >= 0
    assert np.allclose(reg.sum(1), 1.0)
    # Every bone drives some vertices; the regressor uses only vertices near its joint.
    assert (w.max(0) > 0.8).all()
    j = right.rest_joints()
    for k in range(16):
        used = reg[k] > 1e-6
        assert np.linalg.norm(right.v_template[used] - j[k], axis=1).max() < 0.04
    # Tips are driven by their distal bones.
    for tip_id, finger in zip(TIP_VERTEX_IDS, ("thumb", "index", "middle", "ring", "pinky"), strict=True):
        assert w[tip_id].argmax() == FINGER_JOINTS[finger][2]


def test_shape_space_means_something(right: ManoModel) -> None:
    raw = pickle.loads(surrogate_path("right").read_bytes())
    names = raw["shape_names"]
    assert len(names) == 10

    def measure(beta_index: int, value: float) -> dict[str, float]:
        b = np.zeros(10)
        b[beta_index] = value
        v = right.v_template + right.shapedirs @ b
        j = right.J_regressor @ v
        return {
            "length": np.linalg.norm(v[TIP_VERTEX_IDS[2]] - j[0]),
            "palm_width": np.linalg.norm(j[1] - j[7]),
            "finger": np.linalg.norm(v[TIP_VERTEX_IDS[2]] - j[4]),
            "thickness": np.ptp(v[:, 1]),
            "thumb": np.linalg.norm(v[TIP_VERTEX_IDS[0]] - j[13]),
            "pinky": np.linalg.norm(v[TIP_VERTEX_IDS[4]] - j[7]),
        }

    base = measure(0, 0.0)
    grows = {
        "overall_size": "length",
        "palm_width": "palm_width",
        "finger_length": "finger",
        "hand_thickness": "thickness",
        "palm_length": "length",
        "thumb_length": "thumb",
        "pinky_length": "pinky",
    }
    for name, quantity in grows.items():
        after = measure(names.index(name), 1.0)
        assert after[quantity] > base[quantity] * 1.02, name
    size = measure(names.index("overall_size"), 1.0)
    assert size["length"] / base["length"] == pytest.approx(1.05, rel=1e-6)


def test_left_mirrors_right(right: ManoModel, left: ManoModel) -> None:
    flip = np.array([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(left.v_template, right.v_template * flip)
    np.testing.assert_allclose(left.rest_joints(), right.rest_joints() * flip)
    np.testing.assert_array_equal(left.faces, right.faces[:, ::-1])
    np.testing.assert_allclose(left.weights, right.weights)


def _same_pca(fresh: np.ndarray, committed: np.ndarray) -> None:
    """The pose PCA's components agree exactly where the data has variance; its remaining rows
    (the samples' null space, whose basis each LAPACK build picks differently) need only span
    the same subspace."""
    differ = np.flatnonzero(np.abs(fresh - committed).max(1) > 1e-9)
    first = int(differ[0]) if len(differ) else len(committed)
    assert first >= 20, f"hands_components: row {first} of the principal components differs"
    np.testing.assert_allclose(fresh[:first], committed[:first], rtol=0, atol=1e-9)
    rest_f, rest_c = fresh[first:], committed[first:]
    np.testing.assert_allclose(rest_f.T @ rest_f, rest_c.T @ rest_c, atol=1e-9)  # same projector


@pytest.mark.slow
def test_generator_reproduces_committed_pickles(tmp_path) -> None:
    pytest.importorskip("pymeshlab")
    pytest.importorskip("skimage")
    import runpy
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "generate_surrogate_mano.py"
    runpy.run_path(str(script), run_name="generator")["main"](["--out", str(tmp_path)])
    for side in ("right", "left"):
        fresh = pickle.loads((tmp_path / f"SURROGATE_MANO_{side.upper()}.pkl").read_bytes())
        committed = pickle.loads(surrogate_path(side).read_bytes())
        assert fresh.keys() == committed.keys()
        for key, value in committed.items():
            if key == "hands_components":
                _same_pca(fresh[key], value)
            elif isinstance(value, np.ndarray):
                np.testing.assert_allclose(fresh[key], value, rtol=0, atol=1e-12, err_msg=key)
        regressor = fresh["J_regressor"] - committed["J_regressor"]
        assert abs(regressor).max() <= 1e-12
        assert fresh["J_regressor"].nnz == committed["J_regressor"].nnz
