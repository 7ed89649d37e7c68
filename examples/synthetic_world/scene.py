"""The MuJoCo model a synthetic recording is rendered from: one built bench scene, dressed the way
the benchmark's views dress it, plus the skin-coloured canonical hand as a deformable mesh.

Everything is static (rendering only, no physics): the objects sit at their bench poses on the
1.2 x 0.8 m table whose top is z = 0, above a floor. ``aria2mesh.sim.dress`` gives objects their
own colours with dark dots on about 6 mm texels (coarse enough for the SLAM cameras, whose pixel
is about 3.5 mm at 0.5 m, that stereo runs on), the table and floor a fine speckle, and draws the
lights from the same ranges as the benchmark's views, seeded per recording.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from aria2mesh.sim.dress import Surroundings, dress

HAND_GROUP = 1  # geom group of the hand (drawn by default), hidden while the hand is away
HAND_GEOM = "hand_skin"
SKIN_RGBA = (0.86, 0.66, 0.55, 1.0)


def scene_model(
    scene_dir: Path, hand_vertices: np.ndarray, hand_faces: np.ndarray, seed: int | str
) -> tuple[mujoco.MjSpec, list[str], Surroundings]:
    """The dressed model of the built scene ``scene_dir`` with the hand added; returns the spec,
    the object body names in scene order and the surroundings drawn for ``seed``."""
    spec = mujoco.MjSpec.from_file(str(scene_dir / "scene.xml"))
    surroundings = Surroundings.sample(seed)
    names = dress(spec, scene_dir, surroundings)
    spec.add_material(name="skin", rgba=list(SKIN_RGBA), specular=0.15, shininess=0.3)
    spec.add_mesh(
        name="hand_mesh",
        uservert=np.asarray(hand_vertices, float).ravel().tolist(),
        userface=np.asarray(hand_faces, int).ravel().tolist(),
    )
    hand = spec.worldbody.add_body(name="hand")
    hand.add_geom(
        name=HAND_GEOM,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname="hand_mesh",
        material="skin",
        group=HAND_GROUP,
        contype=0,
        conaffinity=0,
    )
    return spec, names, surroundings
