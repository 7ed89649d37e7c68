"""Stub for ``mujoco.rollout`` (see ``__init__.pyi``): the one function the code calls."""

from collections.abc import Sequence

import numpy as np
from mujoco import MjData, MjModel
from numpy.typing import ArrayLike, NDArray

def rollout(
    model: MjModel | Sequence[MjModel],
    data: MjData | Sequence[MjData],
    initial_state: ArrayLike,
    control: ArrayLike | None = None,
    *,
    control_spec: int = 64,
    skip_checks: bool = False,
    nstep: int | None = None,
    initial_warmstart: ArrayLike | None = None,
    state: ArrayLike | None = None,
    sensordata: ArrayLike | None = None,
    chunk_size: int | None = None,
    persistent_pool: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
