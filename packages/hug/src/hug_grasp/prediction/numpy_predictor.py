"""A trained model ready to predict on NumPy: checkpoint -> grasps of the canonical hand,
camera frame, without importing torch (the numpy engine, ``prediction/loading.py``).

The scene is encoded once per (frame, click) and the K flows run as one batch of Euler steps
(``model/numpy_forward.NumpyHugModel``) from noise drawn by NumPy's generator seeded with
``seed``; :func:`grasps_from_states`, which the torch engine shares, turns the 99-d states into
grasps: denormalised with the checkpoint's statistics, decoded (``data/grasp_state.decode``) and
posed with the checkpoint's own hand (``hand/posing.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hug_grasp.data.grasp_state import STATE_DIM, decode
from hug_grasp.data.samples import SampleParams, from_model_frame, to_model_frame
from hug_grasp.hand.posing import HandPosing
from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.io.checkpoint import Checkpoint
from hug_grasp.model.numpy_forward import NumpyHugModel


@dataclass
class NumpyPredictor:
    model: NumpyHugModel
    state_mean: np.ndarray  # (99,) float32
    state_std: np.ndarray  # (99,) float32
    posing: HandPosing
    hand_checksum: str
    side: str
    hand: CanonicalHand | None = None  # the checkpoint's hand (for retargeting its grasps)
    guidance: float = 1.0  # NumpyHugModel.sample's guidance scale (1: none)

    @classmethod
    def from_checkpoint(
        cls, ckpt: Checkpoint, hand: CanonicalHand, *, guidance: float | None = None
    ) -> NumpyPredictor:
        """The model of ``ckpt`` (``prediction/loading.open_checkpoint``) for ``hand``, sampling
        with ``guidance`` (None: the checkpoint's, ``Checkpoint.sampling_guidance``)."""
        model = NumpyHugModel(ckpt.config, ckpt.weights, str(ckpt.folder / "model.safetensors"))
        return cls(
            model,
            ckpt.state_mean,
            ckpt.state_std,
            HandPosing(hand),
            hand.checksum,
            hand.side,
            hand,
            ckpt.sampling_guidance(guidance),
        )

    @property
    def sample_params(self) -> SampleParams:
        return self.model.cfg.sample_params()

    def sample_grasps(
        self, inputs: dict[str, np.ndarray], samples: int, steps: int = 50, seed: int = 0
    ) -> dict[str, np.ndarray]:
        """K grasps for one view's inputs (``data.samples.make_inputs``): camera-frame wrist
        positions, rotations and landmarks, float64."""
        inputs = to_model_frame(inputs, inputs.get("up"), self.model.cfg.frame)
        noise = np.random.default_rng(seed).standard_normal((samples, STATE_DIM), dtype=np.float32)
        z = self.model.sample(inputs, noise, steps, guidance=self.guidance)
        return grasps_from_states(z, inputs, mean=self.state_mean, std=self.state_std, posing=self.posing)


def grasps_from_states(
    z: np.ndarray, inputs: dict[str, np.ndarray], *, mean: np.ndarray, std: np.ndarray, posing: HandPosing
) -> dict[str, np.ndarray]:
    """Both engines' sampled states (K, 99), normalised, in the model's frame -> camera-frame
    ``wrist_position`` (K, 3), ``wrist_rotation`` (K, 3, 3), ``finger_rotations`` (K, 15, 3, 3)
    and ``landmarks`` (K, 21, 3), float64: denormalised with the checkpoint's ``mean`` and
    ``std`` (99,), decoded (``data/grasp_state.decode``), the wrist put back at the query point
    of ``inputs`` (the model's frame), posed by ``posing``, and turned back by the inputs'
    ``R_model_camera`` when the model has its own frame."""
    state = (z * std + mean).astype(np.float64)
    translation, rot, fingers = decode(state)
    wrist = translation + inputs["query"].astype(np.float64)
    out = {
        "wrist_position": wrist,
        "wrist_rotation": rot,
        "finger_rotations": fingers,
        "landmarks": posing(wrist, rot, fingers),
    }
    return from_model_frame(out, inputs.get("R_model_camera"))
