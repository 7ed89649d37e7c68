"""Physical sanity check of a built object: drop it on the table and watch it settle."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from aria2mesh.assets import contact


@dataclass(frozen=True)
class SettleResult:
    settled_after_s: float  # first time after which the body moves < 1 mm for good (within the window)
    drift_after_1s_m: float  # how far the body moves between t = 1 s and t = 2 s
    rest_height_m: float  # height of the body origin at the end (≈ 0 when resting on its base)
    finite: bool

    @property
    def ok(self) -> bool:
        return self.finite and self.settled_after_s <= 1.0 and self.drift_after_1s_m < 1e-3


def drop_on_table(object_xml: Path, height: float = 0.005, seconds: float = 2.0) -> SettleResult:
    """Load object.xml, add the table, release the object ``height`` above it and simulate."""
    spec = mujoco.MjSpec.from_file(str(object_xml))
    hx, hy, hz = contact.TABLE_SIZE
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, hz],
        pos=[0, 0, -hz],
        condim=4,
        friction=[0.9, 0.01, 0.0001],
    )
    body = spec.bodies[1]
    body.pos = [0.0, 0.0, height]
    model = spec.compile()
    data = mujoco.MjData(model)
    steps = round(seconds / model.opt.timestep)
    trace = np.empty((steps, 3))
    for k in range(steps):
        mujoco.mj_step(model, data)
        trace[k] = data.xpos[1]
    finite = bool(np.isfinite(trace).all())
    one_s = round(1.0 / model.opt.timestep)
    drift = float(np.linalg.norm(trace[one_s:] - trace[one_s], axis=1).max()) if finite else np.inf
    # Settled at step k if the body stays within 1 mm of its final position from k on.
    dist = np.linalg.norm(trace - trace[-1], axis=1)
    moving = np.nonzero(dist >= 1e-3)[0]
    settled = (moving[-1] + 1) * model.opt.timestep if len(moving) else 0.0
    return SettleResult(float(settled), drift, float(trace[-1, 2]), finite)
