"""A minimal, hand-written stub for the MuJoCo Python bindings (pybind11 extensions that ship no type
information): only the names this repository's code uses, with signatures from the bindings'
docstrings (mujoco 4.1). The structs' hundreds of fields are typed ``Any`` through ``__getattr__``;
add a name here when the code starts using it."""

from typing import Any, ClassVar, SupportsIndex, SupportsInt

import numpy as np
from mujoco.rendering.classic.renderer import Renderer as Renderer
from numpy.typing import NDArray

_Int = SupportsInt | SupportsIndex

class MjModel:
    @staticmethod
    def from_xml_path(filename: str, assets: dict[str, bytes] | None = None) -> MjModel: ...
    @staticmethod
    def from_xml_string(xml: str, assets: dict[str, bytes] | None = None) -> MjModel: ...
    def __getattr__(self, name: str) -> Any: ...

class MjData:
    def __init__(self, model: MjModel, /) -> None: ...
    def __getattr__(self, name: str) -> Any: ...

class MjSpec:
    def __init__(self) -> None: ...
    @staticmethod
    def from_file(
        filename: str, include: dict[str, bytes] | None = None, assets: dict[str, Any] | None = None
    ) -> MjSpec: ...
    @staticmethod
    def from_string(
        xml: str, include: dict[str, bytes] | None = None, assets: dict[str, Any] | None = None
    ) -> MjSpec: ...
    def compile(self) -> MjModel: ...
    def __getattr__(self, name: str) -> Any: ...

class MjvOption:
    def __init__(self) -> None: ...
    def __getattr__(self, name: str) -> Any: ...

# Enums: pybind11 enum types whose members convert to int.
class _Enum:
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...
    def __int__(self) -> int: ...
    def __index__(self) -> int: ...

class mjtObj(_Enum):
    mjOBJ_BODY: ClassVar[mjtObj]
    mjOBJ_JOINT: ClassVar[mjtObj]
    mjOBJ_GEOM: ClassVar[mjtObj]
    mjOBJ_SITE: ClassVar[mjtObj]
    mjOBJ_CAMERA: ClassVar[mjtObj]
    mjOBJ_MESH: ClassVar[mjtObj]
    mjOBJ_ACTUATOR: ClassVar[mjtObj]

class mjtGeom(_Enum):
    mjGEOM_PLANE: ClassVar[mjtGeom]
    mjGEOM_SPHERE: ClassVar[mjtGeom]
    mjGEOM_CAPSULE: ClassVar[mjtGeom]
    mjGEOM_CYLINDER: ClassVar[mjtGeom]
    mjGEOM_BOX: ClassVar[mjtGeom]
    mjGEOM_MESH: ClassVar[mjtGeom]

class mjtJoint(_Enum):
    mjJNT_FREE: ClassVar[mjtJoint]
    mjJNT_BALL: ClassVar[mjtJoint]
    mjJNT_SLIDE: ClassVar[mjtJoint]
    mjJNT_HINGE: ClassVar[mjtJoint]

class mjtState(_Enum):
    mjSTATE_FULLPHYSICS: ClassVar[mjtState]
    mjSTATE_INTEGRATION: ClassVar[mjtState]

class mjtTexture(_Enum):
    mjTEXTURE_2D: ClassVar[mjtTexture]
    mjTEXTURE_SKYBOX: ClassVar[mjtTexture]

class mjtTextureRole(_Enum):
    mjTEXROLE_RGB: ClassVar[mjtTextureRole]

class mjtBuiltin(_Enum):
    mjBUILTIN_FLAT: ClassVar[mjtBuiltin]
    mjBUILTIN_GRADIENT: ClassVar[mjtBuiltin]

class mjtMark(_Enum):
    mjMARK_RANDOM: ClassVar[mjtMark]

class mjtLightType(_Enum):
    mjLIGHT_DIRECTIONAL: ClassVar[mjtLightType]

# Functions (mujoco._functions, mujoco._render).
def mj_forward(m: MjModel, d: MjData) -> None: ...
def mj_step(m: MjModel, d: MjData, nstep: _Int = 1) -> None: ...
def mj_kinematics(m: MjModel, d: MjData) -> None: ...
def mj_camlight(m: MjModel, d: MjData) -> None: ...
def mj_name2id(m: MjModel, type: _Int, name: str) -> int: ...
def mj_id2name(m: MjModel, type: _Int, id: _Int) -> str | None: ...  # None for an unnamed object
def mj_stateSize(m: MjModel, sig: _Int) -> int: ...
def mj_getState(m: MjModel, d: MjData, state: NDArray[np.float64], sig: _Int) -> None: ...
def mj_setState(m: MjModel, d: MjData, state: NDArray[np.float64], sig: _Int) -> None: ...
def mj_geomDistance(
    m: MjModel, d: MjData, geom1: _Int, geom2: _Int, distmax: float, fromto: NDArray[np.float64] | None
) -> float: ...
def mju_mat2Quat(quat: NDArray[np.float64], mat: NDArray[np.float64]) -> None: ...
def mjr_uploadMesh(m: MjModel, con: Any, meshid: _Int) -> None: ...
