"""A robot hand executing retargeted grasps on one object in MuJoCo: a benchmark object
(``hug sim``) or the estimate of an observed one (``hug execute``, ``execution/verify.py``).

The scene follows the benchmark's protocol (docs/formats.md §9, conventions.md §12), read from
files only: its numbers come from ``bench.json``'s ``protocol`` (aria2mesh's ``ProtocolParams``,
:class:`SimProtocol` here, with the same defaults for older benchmarks). The object's
``object.xml`` stands alone on the protocol's table (top at z = 0), settled under gravity with
the hand parked a metre above; then, per grasp, from the settled state, the floating robot hand
(its MJCF: palm welded to the mocap body ``target``, position actuators named after the
actuated joints) follows the execution plan (``hug_grasp.execution.plan``): pre-grasp,
approach, force-close, lift. Success iff at the end the object touches the hand and not the
table and has risen ``lifted_m``; failures are named by the protocol's thresholds. Before the
run, the planned grasp pose is placed kinematically to measure how deep it would put the hand
into the table (``table_penetration_m``) and into the object (``object_penetration_m``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, cast

import mujoco
import numpy as np

from hug_grasp.execution.plan import Plan
from hug_grasp.robots.config import RobotHandConfig
from hug_grasp.robots.sim_hand import AttachedHand, attach_hand, pose

SUBSTEPS_DT = 0.002
# What each run starts from: the physics and the solver's warm start, so that a grasp's outcome
# does not depend on which grasp ran before it (with the physics alone it did, by ~1e-14 m).
STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class SimProtocol:
    """The protocol numbers a robot-hand simulation uses (names and meanings of ProtocolParams)."""

    settle_s: float = 0.5
    lifted_m: float = 0.1
    final_hold_s: float = 0.2
    lift_m: float = 0.5
    thrown_m: float = 5.0
    slip_rise_m: float = 0.02
    closing_shift_m: float = 0.03
    table_half_m: tuple[float, float, float] = (0.6, 0.4, 0.02)
    table_friction: tuple[float, float, float] = (0.9, 0.01, 0.0001)
    table_solref: tuple[float, float] = (0.004, 1.0)
    table_condim: int = 4
    max_penetration_m: float = 0.01  # the strict SR's: deeper into the object, not a strict success

    @classmethod
    def from_bench(cls, protocol: dict) -> SimProtocol:
        """From ``bench.json``'s ``protocol``; keys it lacks keep their defaults."""
        kinds = {f.name: type(f.default) for f in fields(cls)}  # float, int or tuple
        read = {k: v for k, v in protocol.items() if k in kinds}
        # Each value of its field's type (the checker sees the union of all the fields' types).
        return cls(
            **cast(
                "dict[str, Any]",
                {k: tuple(v) if isinstance(v, list) else kinds[k](v) for k, v in read.items()},
            )
        )


@dataclass
class SimOutcome:
    success: bool
    stage: str  # "success", "pregrasp_contact", "closing_collision", "slip", "drop" or "unstable"
    object_rise_m: float
    contact_error_m: float  # ½ (|d_thumb| + min_f |d_f|), robot fingertips to the object, at the grasp
    penetration_depth_m: float  # deepest hand-object penetration at the grasp (0 when none)
    miss_distance_m: float  # closest hand-object distance at the grasp when not touching (0 otherwise)
    table_penetration_m: float = 0.0  # how deep the planned grasp pose puts the hand into the table
    object_penetration_m: float = 0.0  # ... and into the object (placed kinematically, as for the table)


class RobotGraspSim:
    def __init__(
        self, object_xml: Path | mujoco.MjSpec, config: RobotHandConfig, protocol: SimProtocol | None = None
    ) -> None:
        """``object_xml``: the object's MJCF file, or its spec (one free body, built in memory:
        ``execution/verify.py``'s estimate of an observed object)."""
        self.config, self.protocol = config, protocol or SimProtocol()
        if isinstance(object_xml, mujoco.MjSpec):
            spec = object_xml
        else:
            spec = mujoco.MjSpec.from_file(str(object_xml))
        hx, hy, hz = self.protocol.table_half_m
        spec.worldbody.add_geom(
            name="table",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[hx, hy, hz],
            pos=[0, 0, -hz],
            condim=self.protocol.table_condim,
            friction=list(self.protocol.table_friction),
            solref=list(self.protocol.table_solref),
        )
        attach_hand(spec, config)
        spec.option.timestep = SUBSTEPS_DT
        self.model = m = spec.compile()
        self.hand = AttachedHand(m, config)
        self.object_body = 1
        self.table = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table")
        self.object_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == self.object_body]
        self.data = mujoco.MjData(m)
        self._park()
        mujoco.mj_step(m, self.data, round(self.protocol.settle_s / SUBSTEPS_DT))
        self.rest = self._state()

    def _state(self) -> np.ndarray:
        state = np.empty(mujoco.mj_stateSize(self.model, STATE))
        mujoco.mj_getState(self.model, self.data, state, STATE)
        return state

    def _park(self) -> None:
        T = np.eye(4)
        T[2, 3] = 1.0  # a metre above the table: out of the way while the object settles
        self.hand.place(self.data, T, self.config.open)
        mujoco.mj_forward(self.model, self.data)

    @property
    def object_rest_pose(self) -> np.ndarray:
        mujoco.mj_setState(self.model, self.data, self.rest, STATE)
        mujoco.mj_forward(self.model, self.data)
        return pose(self.model, self.data, self.object_body)

    def _contacts(self) -> tuple[int, int, int]:
        """(hand-object, hand-table, object-table) contact counts."""
        d, hand, obj = self.data, self.hand.geoms, set(self.object_geoms)
        counts = [0, 0, 0]
        for c in d.contact[: d.ncon]:
            pair = {c.geom1, c.geom2}
            if pair & hand and pair & obj:
                counts[0] += 1
            elif pair & hand and self.table in pair:
                counts[1] += 1
            elif pair & obj and self.table in pair:
                counts[2] += 1
        return counts[0], counts[1], counts[2]

    def _distance(self, geoms) -> float:
        """Signed distance (m, negative inside) from the nearest of ``geoms`` to the object."""
        fromto = np.zeros(6)
        return min(
            mujoco.mj_geomDistance(self.model, self.data, g, o, 0.2, fromto)
            for g in geoms
            for o in self.object_geoms
        )

    def planned_table_penetration(self, T: np.ndarray, q: np.ndarray) -> float:
        """How deep (m, 0 when clear) the hand at pose ``T`` with joints ``q`` reaches below the
        table's top (z = 0), placed there kinematically: what the plan asks for, before the table
        (and the soft weld of the palm) push the hand elsewhere. Measured against the top's plane,
        not the table box: a geom deeper than half the box would be nearer its bottom face."""
        mujoco.mj_setState(self.model, self.data, self.rest, STATE)
        return self.hand.depth_below(self.data, T, q, np.array([0.0, 0.0, 1.0]), 0.0)

    def planned_object_penetration(self, T: np.ndarray, q: np.ndarray) -> float:
        """How deep (m, 0 when clear) the hand at pose ``T`` with joints ``q``, placed
        kinematically in the settled scene, reaches into the object: the deepest signed distance
        of its colliding geoms. As for the table, what the plan asks for before the contact
        solver pushes the object (or the hand) aside."""
        self._place(T, q)
        return max(-self._distance(self.hand.colliding), 0.0)

    def planned_tip_positions(self, T: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(fingers, 3) the centres of the fingertip geoms with the hand at pose ``T`` and
        joints ``q``, placed kinematically (thumb first, as ``config.tip_links``)."""
        self._place(T, q)
        return self.data.geom_xpos[self.hand.tip_geoms].copy()

    def _place(self, T: np.ndarray, q: np.ndarray) -> None:
        """The settled scene with the hand put at pose ``T`` and joints ``q`` (no dynamics)."""
        mujoco.mj_setState(self.model, self.data, self.rest, STATE)
        self.hand.place(self.data, T, q)
        self.hand.set_joints(self.data, q)
        mujoco.mj_forward(self.model, self.data)

    def run(self, plan: Plan) -> SimOutcome:
        """Execute one plan (poses in this simulation's frame) from the settled scene, then hold
        it for the protocol's ``final_hold_s``."""
        p = self.protocol
        m, d = self.model, self.data
        k_grasp = int(np.searchsorted(plan.t, plan.phases["approach"][1]))
        in_table = self.planned_table_penetration(plan.T_robot[k_grasp], plan.q[k_grasp])
        in_object = self.planned_object_penetration(plan.T_robot[k_grasp], plan.q[k_grasp])
        mujoco.mj_setState(m, d, self.rest, STATE)
        self.hand.place(d, plan.T_robot[0], plan.q[0])
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        z0 = d.xpos[self.object_body, 2]
        xy0 = d.xpos[self.object_body, :2].copy()
        pre_hand_obj, pre_hand_table, _ = self._contacts()
        dt = np.diff(plan.t, prepend=0.0)
        rise_during, shift, metrics = 0.0, 0.0, None
        for k in range(len(plan.t)):
            self.hand.drive(d, plan.T_robot[k], plan.q[k])
            mujoco.mj_step(m, d, max(1, round(dt[k] / SUBSTEPS_DT)))
            if not np.isfinite(d.qpos).all():
                return SimOutcome(False, "unstable", 0.0, float("nan"), 0.0, 0.0, in_table, in_object)
            t = plan.t[k]
            if metrics is None and t >= plan.phases["approach"][1]:
                tips = [self._distance([g]) for g in self.hand.tip_geoms]
                closest = self._distance(self.hand.geoms)
                metrics = (
                    0.5 * (abs(tips[0]) + min(abs(x) for x in tips[1:])),
                    max(-closest, 0.0),
                    max(closest, 0.0),
                )
            if t <= plan.phases["close"][1]:
                shift = float(np.linalg.norm(d.xpos[self.object_body, :2] - xy0))
            else:
                rise_during = max(rise_during, float(d.xpos[self.object_body, 2] - z0))
        mujoco.mj_step(m, d, round(p.final_hold_s / SUBSTEPS_DT))
        rise = float(d.xpos[self.object_body, 2] - z0)
        hand_obj, _, obj_table = self._contacts()
        metrics = metrics or (float("nan"), 0.0, 0.0)
        if not np.isfinite(d.qpos).all() or np.abs(d.xpos[self.object_body]).max() > p.thrown_m:
            stage = "unstable"
        elif hand_obj > 0 and obj_table == 0 and rise >= p.lifted_m:
            stage = "success"
        elif pre_hand_obj or pre_hand_table:
            stage = "pregrasp_contact"
        elif rise_during > p.slip_rise_m:
            stage = "slip"
        elif shift > p.closing_shift_m:
            stage = "closing_collision"
        else:
            stage = "drop"
        return SimOutcome(stage == "success", stage, rise, *metrics, in_table, in_object)
