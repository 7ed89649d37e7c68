"""How a built scene looks, the same in every renderer: objects in their own colours, a textured
table, a floor, and lighting drawn from stated ranges.

A model trained on one look and scored on another learns the look, so the benchmark's views and
the synthetic recordings (``examples/synthetic_world``) both render a scene through
:func:`dress`:

- each object in its appearance (``assets/appearance.py``) with dark dots on texels of
  ``TEXEL_M`` (about 6 mm) over cylindrical texture coordinates about its z axis. Stereo needs
  texture to match (the SLAM cameras' pixel is about 3.5 mm at 0.5 m, so finer dots average
  away), and a real object is rarely one flat colour;
- the surroundings (:class:`Surroundings`), drawn per scene or recording from a seed within
  ``SURROUNDINGS_RANGES``: table colour and brightness, floor grey, the head light's ambient and
  diffuse parts, the overhead light's direction and strength. The floor is a plane 0.75 m below
  the table top, as in a room, under a grey sky box: nothing is black.
"""

from __future__ import annotations

import colorsys
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import mujoco
import numpy as np
import trimesh

from aria2mesh.assets.appearance import name_seed, read_appearance

TEXEL_M = 0.04 / 7  # object texel: 7 per 4 cm
DOT_DENSITY = 0.45  # fraction of object texels that are dark dots
FLOOR_Z_M = -0.75

# Ranges every renderer draws the surroundings from (uniform, seeded).
SURROUNDINGS_RANGES = {
    "table_hue": (0.04, 0.12),  # wood-like hues
    "table_value": (0.45, 0.7),
    "floor_grey": (0.4, 0.62),
    "head_ambient": (0.28, 0.42),
    "head_diffuse": (0.35, 0.55),
    "light_diffuse": (0.45, 0.75),
    "light_tilt_deg": (0.0, 25.0),
}


@dataclass(frozen=True)
class Surroundings:
    """Table, floor and lights of one rendered scene (colours linear 0-1 RGB)."""

    table_rgb: tuple[float, float, float]
    floor_grey: float
    head_ambient: float
    head_diffuse: float
    light_diffuse: float
    light_dir: tuple[float, float, float]

    @classmethod
    def sample(cls, seed: int | str) -> Surroundings:
        """Drawn uniformly from ``SURROUNDINGS_RANGES``; a string seed is hashed stably."""
        rng = np.random.default_rng(name_seed(seed) if isinstance(seed, str) else seed)
        r = {k: rng.uniform(*v) for k, v in SURROUNDINGS_RANGES.items()}
        table = colorsys.hsv_to_rgb(r["table_hue"], 0.5, r["table_value"])
        tilt, azimuth = np.deg2rad(r["light_tilt_deg"]), rng.uniform(0, 2 * np.pi)
        direction = (np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), -np.cos(tilt))
        dx, dy, dz = (float(d) for d in direction)
        return cls(
            table,
            r["floor_grey"],
            r["head_ambient"],
            r["head_diffuse"],
            r["light_diffuse"],
            (dx, dy, dz),
        )

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def cylindrical_uv(vertices: np.ndarray) -> np.ndarray:
    """(V, 2) texture coordinates about the z axis through the vertices' mean, in texels of
    ``TEXEL_M`` along the circumference and the height (so the dots have a metric size)."""
    v = vertices - vertices.mean(0)
    radius = max(float(np.linalg.norm(v[:, :2], axis=1).max()), 0.01)
    u = (np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi) + 0.5) * (2 * np.pi * radius)
    w = vertices[:, 2] - vertices[:, 2].min()
    return np.stack([u, w], 1) / (TEXEL_M * 7)  # the texture image holds 7 x 7 texels


def _dots(spec: mujoco.MjSpec, name: str, rgb, mark, density: float, size: int) -> str:
    """A ``size``-texel square texture of ``rgb`` with random dots of ``mark``; returns its name."""
    rgb = np.asarray(rgb, float)
    spec.add_texture(
        name=f"{name}_tex",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
        mark=mujoco.mjtMark.mjMARK_RANDOM,
        random=density,
        rgb1=rgb,
        rgb2=rgb * 0.55,
        markrgb=np.asarray(mark, float),
        width=size,
        height=size,
    )
    return f"{name}_tex"


def _material(spec: mujoco.MjSpec, name: str, texture: str, repeat=(1.0, 1.0), specular=0.2) -> str:
    mat = spec.add_material(name=f"{name}_mat", texrepeat=list(repeat), specular=specular)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture
    return f"{name}_mat"


def dress(spec: mujoco.MjSpec, scene_dir: Path, surroundings: Surroundings) -> list[str]:
    """Give a built scene (``aria2mesh build``'s scene.xml, loaded as ``spec``) its look, in place:
    each object's visual mesh gets texture coordinates and its dotted material, the table its
    texture, a floor and the lights are set. Returns the dressed object names."""
    s = surroundings
    spec.visual.headlight.ambient = [s.head_ambient] * 3
    spec.visual.headlight.diffuse = [s.head_diffuse] * 3
    for light in list(spec.lights):
        spec.delete(light)
    spec.worldbody.add_light(
        pos=[0.0, 0.0, 2.0],
        dir=list(s.light_dir),
        diffuse=[s.light_diffuse] * 3,
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
    )
    table_rgb = np.asarray(s.table_rgb)
    _material(spec, "table", _dots(spec, "table", table_rgb, table_rgb * 0.55, 0.5, 128), (3.2, 2.1))
    spec.geom("table").material, spec.geom("table").rgba = "table_mat", [1, 1, 1, 1]
    grey = np.full(3, s.floor_grey)
    _material(spec, "floor", _dots(spec, "floor", grey, grey * 0.64, 0.5, 128), (75, 75))  # 3 mm texels
    spec.add_texture(
        name="sky_tex",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=grey * 1.2,
        rgb2=grey * 0.8,
        width=64,
        height=64,
    )
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[15, 15, 0.1],
        pos=[0, 0, FLOOR_Z_M],
        material="floor_mat",
        contype=0,
        conaffinity=0,
    )
    scene = json.loads((scene_dir / "scene.json").read_text())
    names = []
    for obj in scene["objects"]:
        name, asset = obj["name"], scene_dir / obj["asset"]
        look = read_appearance(asset)
        rgb = np.asarray(look.rgb)
        _material(spec, name, _dots(spec, name, rgb, rgb * 0.5, DOT_DENSITY, 7))
        mesh = spec.mesh(f"{name}_visual")
        surface = trimesh.load(asset / "visual.obj", force="mesh", process=False)
        assert isinstance(surface, trimesh.Trimesh)  # force="mesh" flattens the file into one Trimesh
        mesh.file = ""
        mesh.uservert = surface.vertices.ravel().tolist()
        mesh.userface = surface.faces.ravel().tolist()
        mesh.usertexcoord = cylindrical_uv(surface.vertices).ravel().tolist()
        mesh.userfacetexcoord = surface.faces.ravel().tolist()
        for geom in spec.body(name).geoms:
            if geom.type == mujoco.mjtGeom.mjGEOM_MESH and geom.meshname == f"{name}_visual":
                geom.material, geom.rgba = f"{name}_mat", [1, 1, 1, 1]
        names.append(name)
    return names
