"""Robot hand configs (``hug.robot_hand`` v1, docs/formats.md §11): what retargeting and the
drivers need to know about one hand, next to its URDF.

``ability`` and ``wuji`` are shipped (``hug/robots/<name>_right.{json,urdf}``, written from
``hug_grasp.robots.tables`` by ``write_shipped``); any vendor URDF works with a config of its own.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp import __version__
from hug_grasp.errors import InputError
from hug_grasp.paths import contained
from hug_grasp.robots.mjcf import table_to_mjcf
from hug_grasp.robots.tables import TABLES, HandTable
from hug_grasp.robots.urdf import table_to_urdf

FORMAT, VERSION = "hug.robot_hand", 1
FINGERS = ("thumb", "index", "middle", "ring", "pinky")
TIP_LANDMARKS = {"thumb": 4, "index": 8, "middle": 12, "ring": 16, "pinky": 20}


@dataclass(frozen=True)
class Coupling:
    name: str
    source: str
    multiplier: float
    offset: float


@dataclass(frozen=True)
class Correspondence:
    landmark: int  # OpenPose index of the MANO landmark
    link: str
    weight: float


@dataclass(frozen=True)
class RobotHandConfig:
    path: Path
    name: str
    side: str
    urdf: Path
    mjcf: Path | None  # for simulation: palm body welded to a mocap body "target"
    palm_link: str
    joints: list[str]  # actuated, in command order
    lower: np.ndarray  # (n,) radians
    upper: np.ndarray
    open: np.ndarray  # pre-grasp joint values
    coupled: list[Coupling]
    tip_links: dict[str, str]
    correspondences: list[Correspondence]
    T_palm_robot: np.ndarray  # (4, 4): robot hand frame -> MANO palm frame
    pregrasp_offset: np.ndarray  # (3,) metres, robot hand frame
    retarget: dict
    force_close: dict
    driver: dict


def _require(doc: dict, key: str, path: Path):
    if key not in doc:
        raise InputError(f"{path}: missing key {key!r} (hug.robot_hand v1, docs/formats.md §11)")
    return doc[key]


def _number(entry: object, key: str, where: str, default: float | None = None) -> float:
    value = entry.get(key, default) if isinstance(entry, dict) else None
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise InputError(f"{where}.{key}: expected a finite number, got {value!r}")
    return float(value)


def _text(entry: object, key: str, where: str) -> str:
    value = entry.get(key) if isinstance(entry, dict) else None
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}.{key}: expected a name, got {value!r}")
    return value


def _list(doc: dict, key: str, path: Path) -> list:
    value = _require(doc, key, path)
    if not isinstance(value, list) or not value:
        raise InputError(f"{path}: {key}: expected a non-empty list, got {value!r}")
    return value


def _rigid(value: object, where: str) -> np.ndarray:
    """A 4x4 rigid transform: finite, rotation orthonormal with det +1, last row 0 0 0 1."""
    try:
        T = np.asarray(value, np.float64)
    except (TypeError, ValueError):
        T = np.zeros(0)
    if T.shape != (4, 4) or not np.isfinite(T).all() or not np.allclose(T[3], [0, 0, 0, 1]):
        raise InputError(f"{where}: expected a finite 4x4 rigid transform")
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise InputError(f"{where}: the rotation is not orthonormal with det +1 (a scale or a mirror)")
    return T


def read_robot_hand(path: str | os.PathLike[str]) -> RobotHandConfig:
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: expected a hug.robot_hand JSON file ({exc})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path}: expected a JSON object (hug.robot_hand), got {type(doc).__name__}")
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise InputError(f"{path}: expected {FORMAT} version {VERSION}, got {doc.get('format')!r}")
    joints = _list(doc, "joints", path)
    names, lower, upper, open_q = [], [], [], []
    for k, joint in enumerate(joints):
        where = f"{path}: joints[{k}]"
        names.append(_text(joint, "name", where))
        lower.append(_number(joint, "lower", where))
        upper.append(_number(joint, "upper", where))
        if lower[-1] >= upper[-1]:
            raise InputError(f"{where}: lower {lower[-1]} is not below upper {upper[-1]} (limits swapped?)")
        open_q.append(_number(joint, "open", where, 0.0))
        if not lower[-1] <= open_q[-1] <= upper[-1]:
            raise InputError(f"{where}.open: {open_q[-1]} is outside [{lower[-1]}, {upper[-1]}]")
    if len(set(names)) != len(names):
        raise InputError(f"{path}: joints: a joint is listed twice")
    description = _require(doc, "description", path)
    if not isinstance(description, dict):
        raise InputError(f"{path}: description: expected an object {{urdf, mjcf}}, got {description!r}")
    urdf = contained(path.parent, description.get("urdf"), f"{path}: description.urdf")
    mjcf = (
        contained(path.parent, description["mjcf"], f"{path}: description.mjcf")
        if description.get("mjcf")
        else None
    )
    if not urdf.is_file():
        raise InputError(f"{path}: description urdf {urdf} not found")
    T = _rigid(_require(doc, "T_palm_robot", path), f"{path}: T_palm_robot")
    tips = _require(doc, "tip_links", path)
    if not isinstance(tips, dict) or not all(isinstance(v, str) for v in tips.values()):
        raise InputError(f"{path}: tip_links: expected an object finger -> link name, got {tips!r}")
    if "thumb" not in tips or len(tips) < 2:
        raise InputError(f"{path}: tip_links: expected the thumb and at least one finger")
    correspondences = []
    for k, c in enumerate(_list(doc, "correspondences", path)):
        where = f"{path}: correspondences[{k}]"
        landmark = c.get("landmark") if isinstance(c, dict) else None
        if isinstance(landmark, bool) or not isinstance(landmark, int) or not 0 <= landmark <= 20:
            raise InputError(f"{where}.landmark: expected an OpenPose index 0..20, got {landmark!r}")
        weight = _number(c, "weight", where, 1.0)
        if weight < 0:
            raise InputError(f"{where}.weight: expected >= 0, got {weight}")
        correspondences.append(Correspondence(landmark, _text(c, "link", where), weight))
    coupled = []
    for k, c in enumerate(doc.get("coupled", [])):
        where = f"{path}: coupled[{k}]"
        coupled.append(
            Coupling(
                _text(c, "name", where),
                _text(c, "source", where),
                _number(c, "multiplier", where),
                _number(c, "offset", where),
            )
        )
    pregrasp = np.asarray(_require(doc, "pregrasp_offset", path), np.float64)
    if pregrasp.shape != (3,) or not np.isfinite(pregrasp).all():
        raise InputError(f"{path}: pregrasp_offset: expected 3 finite numbers (metres)")
    return RobotHandConfig(
        path=path,
        name=doc.get("name", path.stem),
        side=doc.get("side", "right"),
        urdf=urdf,
        mjcf=mjcf,
        palm_link=_require(doc, "palm_link", path),
        joints=names,
        lower=np.array(lower, np.float64),
        upper=np.array(upper, np.float64),
        open=np.array(open_q, np.float64),
        coupled=coupled,
        tip_links=dict(tips),
        correspondences=correspondences,
        T_palm_robot=T,
        pregrasp_offset=pregrasp,
        retarget={
            "method": "position",
            "huber_delta": 0.02,
            "max_iters": 40,
            "tolerance": 1e-9,
            **doc.get("retarget", {}),
        },
        force_close={"delta": 0.15, "max_effort": None, **doc.get("force_close", {})},
        driver={"kind": "mujoco", "options": {}, **doc.get("driver", {})},
    )


def load_robot_hand(name_or_path: str) -> RobotHandConfig:
    """A shipped hand by name (``ability``, ``wuji``) or a config file."""
    if name_or_path in TABLES:
        return read_robot_hand(Path(str(resources.files("hug_grasp.robots") / f"{name_or_path}_right.json")))
    path = Path(name_or_path)
    if path.suffix != ".json" or not path.is_file():
        raise InputError(
            f"robot hand {name_or_path!r}: expected {', '.join(TABLES)} or a hug.robot_hand JSON file"
        )
    return read_robot_hand(path)


def _transform(translation, angle_y_deg: float = 0.0) -> list[list[float]]:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("y", angle_y_deg, degrees=True).as_matrix()
    T[:3, 3] = translation
    return np.round(T, 12).tolist()


def shipped_config(table: HandTable) -> dict:
    """The config document of a shipped hand (docs/formats.md §11: the paper's offsets)."""
    actuated = [j for j in table.joints if j.axis is not None and j.mimic is None]
    coupled = [
        {"name": j.name, "source": j.mimic[0], "multiplier": j.mimic[1], "offset": j.mimic[2]}
        for j in table.joints
        if j.mimic is not None
    ]
    corr = [{"landmark": TIP_LANDMARKS[f], "link": link, "weight": 1.0} for f, link in table.tips.items()]
    if table.name == "ability":
        open_pose = {"thumb_q1": -0.6}  # rotator part-way out, so the thumb opposes on closing
        inner = {"thumb": ("thumb_L2", 2), **{f: (f"{f}_L2", TIP_LANDMARKS[f] - 2) for f in FINGERS[1:]}}
        # The second phalanges weigh 0.5 (chosen on val: docs/results_log.md, "The Ability hand's
        # second phalanges").
        corr += [{"landmark": lm, "link": link, "weight": 0.5} for link, lm in inner.values()]
        offsets = {
            "T_palm_robot": _transform([0.020, 0.0, 0.025], 10.0),
            "pregrasp_offset": [-0.04, 0.0, -0.01],
        }
    else:
        open_pose = {}
        for i, f in enumerate(FINGERS, start=1):  # link3 / link4 pair with PIP / DIP (thumb: MCP / IP)
            corr += [
                {"landmark": TIP_LANDMARKS[f] - 2, "link": f"finger{i}_link3", "weight": 0.3},
                {"landmark": TIP_LANDMARKS[f] - 1, "link": f"finger{i}_link4", "weight": 0.3},
            ]
        offsets = {"T_palm_robot": _transform([0.0, 0.0, 0.0]), "pregrasp_offset": [-0.05, 0.0, -0.02]}
    joints = [
        {
            "name": j.name,
            "lower": j.lower,
            "upper": j.upper,
            "open": float(np.clip(open_pose.get(j.name, 0.0), j.lower, j.upper)),
        }
        for j in actuated
    ]
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": table.name,
        "side": "right",
        "description": {"urdf": f"{table.name}_right.urdf", "mjcf": f"{table.name}_right.xml"},
        "palm_link": "palm",
        "joints": joints,
        "coupled": coupled,
        "tip_links": table.tips,
        "correspondences": corr,
        **offsets,
        "retarget": {"method": "vector", "huber_delta": 0.02, "max_iters": 40, "tolerance": 1e-9},
        "force_close": {"delta": 0.15, "max_effort": None},
        "driver": {"kind": "mujoco", "options": {}},
        "created_by": f"hug {__version__}",
    }


def write_shipped(folder: Path) -> list[Path]:
    """(Re)write ``<name>_right.json``, ``.urdf`` and ``.xml`` (MJCF) of every shipped hand."""
    written = []
    for name, table in TABLES.items():
        (folder / f"{name}_right.urdf").write_text(table_to_urdf(table))
        (folder / f"{name}_right.xml").write_text(table_to_mjcf(table))
        written.append(folder / f"{name}_right.xml")
        doc = shipped_config(table)
        doc["created_by"] = "hug"  # no version in shipped files: they change only with the tables
        (folder / f"{name}_right.json").write_text(json.dumps(doc, indent=2) + "\n")
        written += [folder / f"{name}_right.urdf", folder / f"{name}_right.json"]
    return written


if __name__ == "__main__":  # python -m hug_grasp.robots.config: refresh the shipped files
    for p in write_shipped(Path(__file__).parent):
        print(p)
