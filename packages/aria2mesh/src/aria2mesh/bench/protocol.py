"""The evaluation protocol of the paper, run as batched open-loop MuJoCo rollouts.

Per grasp, in a fresh single-object scene: the object rests on the table (settled once under
gravity); the position-actuated hand from ``aria2mesh hand bake`` starts at the pre-grasp (the
grasp's wrist pose moved back 3 cm along the palm normal and 3 cm along the finger direction --
the two non-lateral wrist axes -- with the fingers open); the wrist then moves to the grasp while
the fingers close to the grasp's angles plus a small extra flexion; the hand squeezes, lifts
0.5 m straight up and holds. Success iff, at the end, the object touches the hand and not the
table and has risen with the hand. The control schedule is open loop, so every grasp of an
object runs in one ``mujoco.rollout`` call (threads over grasps), which is deterministic: the
same inputs give the same outcomes, in any batch order, serial or parallel.

Failure stages: ``pregrasp_contact`` (the hand touches the object or table at the pre-grasp),
``closing_collision`` (the object is pushed or knocked over while closing), ``slip`` (it rose but
was lost during the lift), ``drop`` (never lifted), ``unstable`` (the simulation diverged).

**Strict success.** The paper's test does not look inside the object: a hand that starts deep in
it can still lift it. The strict test (``bench.evaluate``) also fails a grasp whose hand, at the
grasp pose, penetrates the object deeper than ``max_penetration_m`` (stage ``deep_penetration``).
Results report both rates side by side; the paper's is the one its tables compare with.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout
from scipy.spatial.transform import Rotation

from aria2mesh.assets import contact
from aria2mesh.errors import InputError
from aria2mesh.io.canonical_hand import CanonicalHand

# The table's friction (slide, torsion, roll) and solref as numbers (contact.TABLE holds MJCF text).
_slide, _torsion, _roll = (float(v) for v in contact.TABLE["friction"].split())
_timeconst, _dampratio = (float(v) for v in contact.TABLE["solref"].split())


@dataclass(frozen=True)
class ProtocolParams:
    pregrasp_offset_m: float = 0.03  # along each of the palm normal and finger axis
    extra_flexion_rad: float = 0.15  # added to every finger joint's bend while closing
    hold_s: float = 0.1  # at the pre-grasp
    approach_s: float = 0.5  # pre-grasp -> grasp, fingers closing
    squeeze_s: float = 0.2
    lift_m: float = 0.5
    lift_s: float = 0.8
    final_hold_s: float = 0.2
    settle_s: float = 0.5  # object alone, before the trials
    lifted_m: float = 0.1  # the object must have risen this much with the hand
    max_penetration_m: float = 0.01  # strict success: the grasp pose may not penetrate deeper
    # How a failure is named (the first that applies): "unstable" when the object ends farther
    # than thrown_m from the origin; "pregrasp_contact" when the hand touched anything at the
    # pre-grasp; "slip" when the object rose more than slip_rise_m during the lift but fell
    # back; "closing_collision" when closing pushed it more than closing_shift_m sideways;
    # else "drop".
    thrown_m: float = 5.0
    slip_rise_m: float = 0.02
    closing_shift_m: float = 0.03
    # The table every object stands on (top at z = 0): half extents and friction (slide,
    # torsion, roll), as aria2mesh.assets.contact builds it; robot-hand simulations read them.
    table_half_m: tuple[float, float, float] = contact.TABLE_SIZE
    table_friction: tuple[float, float, float] = (_slide, _torsion, _roll)
    table_solref: tuple[float, float] = (_timeconst, _dampratio)
    table_condim: int = int(contact.TABLE["condim"])

    @property
    def total_s(self) -> float:
        return self.hold_s + self.approach_s + self.squeeze_s + self.lift_s + self.final_hold_s

    @classmethod
    def from_bench(cls, protocol: object, where: str) -> ProtocolParams:
        """``bench.json``'s ``protocol`` object: keys it lacks keep their defaults; an unknown key
        (a protocol this aria2mesh does not run) or a value of the wrong kind (not a finite
        number, a list of another length) is an ``InputError`` naming ``where`` and the key."""
        if not isinstance(protocol, dict):
            raise InputError(f"{where}: expected an object, got {type(protocol).__name__}")
        defaults = {f.name: getattr(cls(), f.name) for f in fields(cls)}
        unknown = sorted(set(protocol) - set(defaults))
        if unknown:
            raise InputError(
                f"{where}: unknown keys {', '.join(unknown)} (a protocol from a newer aria2mesh?)"
            )
        values = {}
        for key, value in protocol.items():
            default = defaults[key]
            items = list(value) if isinstance(value, list | tuple) else [value]
            if isinstance(default, tuple) != isinstance(value, list | tuple) or (
                isinstance(default, tuple) and len(items) != len(default)
            ):
                raise InputError(f"{where}.{key}: expected {_kind(default)}, got {value!r}")
            if not all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in items
            ):
                raise InputError(f"{where}.{key}: expected {_kind(default)}, got {value!r}")
            if isinstance(default, int) and not isinstance(value, int):
                raise InputError(f"{where}.{key}: expected {_kind(default)}, got {value!r}")
            # A tuple takes the list's numbers, a number its one item (items is [value]).
            values[key] = (
                tuple(float(v) for v in items) if isinstance(default, tuple) else type(default)(items[0])
            )
        return cls(**values)


def _kind(default: object) -> str:
    if isinstance(default, tuple):
        return f"a list of {len(default)} finite numbers"
    return "an integer" if isinstance(default, int) else "a finite number"


@dataclass
class Outcome:
    success: bool
    stage: str  # "success" or a failure stage
    object_rise_m: float
    object_shift_m: float  # horizontal displacement of the object during closing
    hand_contacts: int
    extra: dict = field(default_factory=dict)


def best_yaw(rotation: np.ndarray, samples: int = 72) -> float:
    """The turn about world z that makes ``Rz(yaw) @ rotation`` the smallest rotation."""
    yaws = np.linspace(-np.pi, np.pi, samples, endpoint=False)
    angles = Rotation.from_euler("z", yaws[:, None]) * Rotation.from_matrix(rotation)
    return float(yaws[int(np.argmin(angles.magnitude()))])


class GraspSim:
    """One object on the table plus the simulation hand, ready for batched protocol rollouts."""

    def __init__(
        self, object_xml: Path, sim_hand_dir: Path, hand: CanonicalHand, params: ProtocolParams | None = None
    ) -> None:
        self.params = params or ProtocolParams()
        info = json.loads((sim_hand_dir / "hand.json").read_text())
        self.map = info["sides"][hand.side]
        spec = mujoco.MjSpec.from_file(str(object_xml))
        hx, hy, hz = self.params.table_half_m
        spec.worldbody.add_geom(
            name="table",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[hx, hy, hz],
            pos=[0, 0, -hz],
            condim=self.params.table_condim,
            friction=list(self.params.table_friction),
            solref=list(self.params.table_solref),
        )
        hand_spec = mujoco.MjSpec.from_file(str(sim_hand_dir / self.map["model"]))
        frame = spec.worldbody.add_frame()
        frame.attach_body(hand_spec.body(hand_spec.bodies[1].name), "", "")
        # Actuators, defaults and assets come across with the attached body.
        self.model = spec.compile()
        m = self.model
        self.object_body = 1
        ids = lambda kind, names: [mujoco.mj_name2id(m, kind, n) for n in names]
        self.slide_qpos = [m.jnt_qposadr[j] for j in ids(mujoco.mjtObj.mjOBJ_JOINT, self.map["wrist_slides"])]
        self.ball_qpos = [m.jnt_qposadr[j] for j in ids(mujoco.mjtObj.mjOBJ_JOINT, self.map["ball_joints"])]
        self.slide_act = ids(mujoco.mjtObj.mjOBJ_ACTUATOR, self.map["wrist_slide_actuators"])
        self.ball_act = [ids(mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in self.map["ball_actuators"]]
        self.table_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table")
        hand_root = mujoco.mj_name2id(
            m, mujoco.mjtObj.mjOBJ_BODY, self.map["ball_joints"][0].replace("_wrist_ball", "_wrist")
        )
        self.hand_bodies = {b for b in range(m.nbody) if self._is_descendant(b, hand_root)}
        self.object_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] == self.object_body}
        self.rest_wrist = np.array(self.map["rest_wrist_position"])
        self.bend_axes = hand["anatomy_frames"][:, :, 2]  # (15, 3): bend axis l of each joint, MANO frame
        self.rest_state = self._settle()

    def _is_descendant(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = self.model.body_parentid[body]
        return False

    def _park_hand(self, data: mujoco.MjData) -> None:
        data.qpos[self.slide_qpos[2]] = 1.0  # a metre above: out of the way
        data.ctrl[self.slide_act[2]] = 1.0
        for adr in self.ball_qpos:
            data.qpos[adr : adr + 4] = [1, 0, 0, 0]

    def _settle(self) -> np.ndarray:
        """Full physics state with the object at rest on the table (hand parked)."""
        data = mujoco.MjData(self.model)
        self._park_hand(data)
        mujoco.mj_forward(self.model, data)
        mujoco.mj_step(self.model, data, round(self.params.settle_s / self.model.opt.timestep))
        state = np.empty(mujoco.mj_stateSize(self.model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        mujoco.mj_getState(self.model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        return state

    @property
    def object_rest_pose(self) -> np.ndarray:
        """4x4 pose of the object body after settling (world frame)."""
        data = mujoco.MjData(self.model)
        mujoco.mj_setState(self.model, data, self.rest_state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_kinematics(self.model, data)
        t = np.eye(4)
        t[:3, :3] = data.xmat[self.object_body].reshape(3, 3)
        t[:3, 3] = data.xpos[self.object_body]
        return t

    # --- schedules ------------------------------------------------------------------------------

    def _targets(
        self,
        wrist_pos: np.ndarray,
        wrist_rot: np.ndarray,
        fingers: np.ndarray,
        palm_axes: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Initial qpos/ctrl pieces and the (nstep, nu) control schedule of one grasp."""
        p = self.params
        dt = self.model.opt.timestep
        x_palm, z_palm = wrist_rot @ palm_axes[:, 0], wrist_rot @ palm_axes[:, 2]
        pre = wrist_pos - p.pregrasp_offset_m * (x_palm + z_palm)
        wrist_vec = Rotation.from_matrix(wrist_rot).as_rotvec()
        bend = Rotation.from_rotvec(self.bend_axes * p.extra_flexion_rad)
        closed = (Rotation.from_matrix(fingers) * bend).as_rotvec()
        n = [round(s / dt) for s in (p.hold_s, p.approach_s, p.squeeze_s, p.lift_s, p.final_hold_s)]
        total = sum(n)
        ctrl = np.zeros((total, self.model.nu))
        s = np.zeros(total)  # 0 -> 1 along the approach
        lift = np.zeros(total)
        a, b = n[0], n[0] + n[1]
        u = np.linspace(0, 1, n[1], endpoint=False) + 1.0 / n[1]
        s[a:b] = u * u * (3 - 2 * u)
        s[b:] = 1.0
        c = b + n[2]
        v = np.linspace(0, 1, n[3], endpoint=False) + 1.0 / n[3]
        lift[c : c + n[3]] = v * v * (3 - 2 * v)
        lift[c + n[3] :] = 1.0
        pos = pre[None] + s[:, None] * (wrist_pos - pre)[None]
        pos[:, 2] += lift * p.lift_m
        ctrl[:, self.slide_act] = pos - self.rest_wrist
        ctrl[:, self.ball_act[0]] = wrist_vec
        for j in range(15):
            ctrl[:, self.ball_act[j + 1]] = s[:, None] * closed[j][None]
        return pre, ctrl

    def initial_state(self, pre: np.ndarray, wrist_rot: np.ndarray, yaw: float = 0.0) -> np.ndarray:
        """Full physics state at the pre-grasp; the settled object turned by ``yaw`` about the
        vertical axis through the origin (the table is the same from every direction)."""
        data = mujoco.MjData(self.model)
        mujoco.mj_setState(self.model, data, self.rest_state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        adr = self.model.jnt_qposadr[self.model.body_jntadr[self.object_body]]
        turn = Rotation.from_euler("z", yaw)
        data.qpos[adr : adr + 3] = turn.apply(data.qpos[adr : adr + 3])
        q = data.qpos[adr + 3 : adr + 7]
        data.qpos[adr + 3 : adr + 7] = (turn * Rotation.from_quat(q, scalar_first=True)).as_quat(
            scalar_first=True
        )
        for k, adr in enumerate(self.slide_qpos):
            data.qpos[adr] = pre[k] - self.rest_wrist[k]
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, wrist_rot.ravel())
        data.qpos[self.ball_qpos[0] : self.ball_qpos[0] + 4] = quat
        for adr in self.ball_qpos[1:]:
            data.qpos[adr : adr + 4] = [1, 0, 0, 0]
        data.qvel[:] = 0
        state = np.empty(mujoco.mj_stateSize(self.model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        mujoco.mj_getState(self.model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        return state

    # --- running --------------------------------------------------------------------------------

    def prepare(
        self,
        wrist_pos: np.ndarray,
        wrist_rot: np.ndarray,
        fingers: np.ndarray,
        palm_axes: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Initial states (N, nstate) and control schedules (N, nstep, nu) of N grasps."""
        starts, controls = [], []
        for k in range(len(wrist_pos)):
            # The wrist servo acts on the rotation vector, which wraps at pi: turn the whole trial
            # about the vertical (physically the same trial) so the wrist rotation stays small.
            yaw = best_yaw(wrist_rot[k])
            turn = Rotation.from_euler("z", yaw).as_matrix()
            pos, rot = turn @ wrist_pos[k], turn @ wrist_rot[k]
            pre, ctrl = self._targets(pos, rot, fingers[k], palm_axes)
            starts.append(self.initial_state(pre, rot, yaw))
            controls.append(ctrl)
        return np.array(starts), np.array(controls)

    def run(
        self,
        wrist_pos: np.ndarray,
        wrist_rot: np.ndarray,
        fingers: np.ndarray,
        palm_axes: np.ndarray,
        threads: int = 1,
    ) -> list[Outcome]:
        """Outcomes of N grasps (world frame): (N, 3), (N, 3, 3), (N, 15, 3, 3)."""
        if len(wrist_pos) == 0:
            return []
        starts, controls = self.prepare(wrist_pos, wrist_rot, fingers, palm_axes)
        pregrasp_contacts = [self._contacts_at(s) for s in starts]
        datas = [mujoco.MjData(self.model) for _ in range(max(1, threads))]
        state, _ = rollout.rollout(self.model, datas, starts, controls)
        return [self._judge(state[k], starts[k], pregrasp_contacts[k]) for k in range(len(starts))]

    def _contacts_at(self, state: np.ndarray) -> tuple[int, int]:
        """(hand-object, hand-table) contact counts in a full physics state."""
        data = mujoco.MjData(self.model)
        mujoco.mj_setState(self.model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_forward(self.model, data)
        return self._count(data)

    def _count(self, data: mujoco.MjData) -> tuple[int, int]:
        m = self.model
        ho = ht = 0
        for c in data.contact[: data.ncon]:
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            hand1, hand2 = b1 in self.hand_bodies, b2 in self.hand_bodies
            if hand1 != hand2:
                other = c.geom2 if hand1 else c.geom1
                if other in self.object_geoms:
                    ho += 1
                elif other == self.table_geom:
                    ht += 1
        return ho, ht

    def _object_table_contacts(self, data: mujoco.MjData) -> int:
        pairs = [(c.geom1, c.geom2) for c in data.contact[: data.ncon]]
        return sum(
            (a in self.object_geoms and b == self.table_geom)
            or (b in self.object_geoms and a == self.table_geom)
            for a, b in pairs
        )

    def _judge(self, traj: np.ndarray, start: np.ndarray, pre_contacts: tuple[int, int]) -> Outcome:
        m, p = self.model, self.params
        data = mujoco.MjData(m)
        if not np.isfinite(traj).all():
            return Outcome(False, "unstable", 0.0, 0.0, 0, {"reason": "NaN in the simulation state"})
        obj_adr = m.jnt_qposadr[m.body_jntadr[self.object_body]]
        z0 = start[1 + obj_adr + 2]  # state layout: time, qpos, ...
        xy0 = start[1 + obj_adr : 1 + obj_adr + 2]
        obj_z = traj[:, 1 + obj_adr + 2]
        obj_xy = traj[:, 1 + obj_adr : 1 + obj_adr + 2]
        dt = m.opt.timestep
        lift_start = round((p.hold_s + p.approach_s + p.squeeze_s) / dt) - 1
        shift = float(np.linalg.norm(obj_xy[lift_start] - xy0))
        if np.abs(traj[:, 1 + obj_adr : 1 + obj_adr + 3]).max() > p.thrown_m:
            return Outcome(False, "unstable", float(obj_z[-1] - z0), shift, 0, {"reason": "object thrown"})
        mujoco.mj_setState(m, data, traj[-1], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_forward(m, data)
        hand_obj, _ = self._count(data)
        on_table = self._object_table_contacts(data) > 0
        rise = float(obj_z[-1] - z0)
        if not on_table and hand_obj > 0 and rise >= p.lifted_m:
            return Outcome(True, "success", rise, shift, hand_obj)
        if pre_contacts[0] > 0 or pre_contacts[1] > 0:
            stage = "pregrasp_contact"
        elif float(obj_z[lift_start:].max() - z0) > p.slip_rise_m:
            stage = "slip"
        elif shift > p.closing_shift_m:
            stage = "closing_collision"
        else:
            stage = "drop"
        return Outcome(False, stage, rise, shift, hand_obj)
