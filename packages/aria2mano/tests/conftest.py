from __future__ import annotations

import numpy as np
import pytest
import torch

from aria2mano.hand.anatomy import anatomy_frames
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import ManoModel, load_mano


@pytest.fixture(scope="session")
def right() -> ManoModel:
    return load_mano("right")


@pytest.fixture(scope="session")
def left() -> ManoModel:
    return load_mano("left")


@pytest.fixture(scope="session")
def layer64(right: ManoModel) -> ManoLayer:
    return ManoLayer(right, dtype=torch.float64)


@pytest.fixture(scope="session")
def frames_right(right: ManoModel) -> torch.Tensor:
    return torch.as_tensor(anatomy_frames(right.rest_joints(), "right"))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)
