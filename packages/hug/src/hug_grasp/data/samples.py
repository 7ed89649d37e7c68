"""One dataset entry -> one training sample (docs/formats.md §6 in, model inputs out).

Per sample, in the camera frame of the 224 x 224 entry (metres):
- ``image`` (3, 224, 224) uint8 RGB (gray entries repeat their channel; the model scales it);
- the depth back-projected with the entry's K to a point cloud; the **query point** is the
  depth of a pixel on the object mask (the entry's click, or a random mask pixel when training);
- the points within ``radius_m`` (0.3) of the query, ``n_points`` (4096) of them sampled (with
  replacement when fewer), with their colours;
- ``target`` (99,): the grasp state (``data/grasp_state.py``, conventions §8) relative to the
  query point, before normalisation.

With ``frame="gravity"`` the points, the query and the target are turned about the camera
centre into the gravity frame of the view (:func:`gravity_rotation`: z up, x the horizontal
direction from the camera to the query), and ``R_model_camera`` (3, 3) holds that turn: the
grasp a model predicts there is the same for every camera elevation and roll. Up comes from the
entry's ``T_world_camera`` (world z up, docs/formats.md §6) when training, from the frame's pose
or its support plane when predicting (``prediction/frame.py``).

Every input is a NumPy array (the training stream's ``collate`` makes tensors of a batch), so
prediction on the NumPy engine never imports torch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hug_grasp.data.grasp_state import encode
from hug_grasp.errors import CorruptEntry, InputError


@dataclass(frozen=True)
class SampleParams:
    n_points: int = 4096
    radius_m: float | None = 0.3  # None: no crop (an ablation)
    min_points: int = 64  # fewer in the crop: the entry is unusable
    random_query: bool = True  # training: any mask pixel; evaluation: the entry's click
    # Training augmentations (0: off), each keeping the grasp valid (:func:`roll_entry`):
    roll_deg: float = 0.0  # the whole view rolled about the optical axis by U(-roll, roll)
    colour_jitter: float = 0.0  # RGB scaled by U(1 - j, 1 + j) per channel (image and points)
    frame: str = "camera"  # or "gravity": points, query and target in the view's gravity frame
    # Where a training query falls (random_query): "mask", any pixel of the object mask (the
    # paper's); "contact", a mask pixel whose point lies within query_contact_m of the point
    # nearest the grasp's fingertips (:func:`contact_pixels`), so that the query says where
    # on the object the hand goes; "click", the entry's own click, as evaluation queries it
    # (a benchmark's clicks are the labelled pixel deepest inside the object).
    query: str = "mask"
    query_contact_m: float = 0.02

    def __post_init__(self) -> None:
        if self.query not in QUERIES:
            raise InputError(f"train.query {self.query!r}: expected one of {', '.join(QUERIES)}")


def contact_pixels(
    xyz: np.ndarray, flat: np.ndarray, landmarks: np.ndarray, within_m: float, where: str
) -> np.ndarray:
    """The flat pixel indices among ``flat`` (valid depth on the object mask; ``xyz`` (3, len(flat))
    their back-projected points, metres) whose points lie within ``within_m`` of the one nearest
    the centre of the grasp's fingertips (``landmarks`` (21, 3), camera frame): where the hand
    touches the object as the view sees it. An ``InputError`` naming ``where`` when the grasp has
    no landmarks of that shape."""
    tips = np.asarray(landmarks, np.float64)
    if tips.shape != (21, 3):
        raise InputError(f"{where}: grasp.landmarks: expected 21 x 3 for train.query contact")
    centre = tips[FINGERTIPS].mean(0)
    d = np.sqrt(np.square(xyz - centre[:, None].astype(np.float32)).sum(0))
    return flat[d <= d.min() + within_m]


def grasp_target(grasp: dict, query: np.ndarray) -> np.ndarray:
    """The grasp state (``grasp_state.encode``) of an entry's camera-frame grasp."""
    return encode(grasp["wrist_position"], grasp["wrist_rotation"], grasp["finger_rotations"], query)


FRAMES = ("camera", "gravity")
QUERIES = ("mask", "contact", "click")
FINGERTIPS = [4, 8, 12, 16, 20]  # OpenPose landmark indices of the thumb and finger tips


def gravity_rotation(up: np.ndarray, query: np.ndarray) -> np.ndarray:
    """(3, 3) rotation R from the camera frame to the view's gravity frame (v_gravity = R v_camera):
    rows x, y, z with z = ``up`` (unit, camera frame), x the direction from the camera centre to
    ``query`` made horizontal, y = z × x. When the camera looks straight along gravity, x is the
    camera's x axis made horizontal. Raises ``InputError`` for an up that is not finite or zero."""
    up = np.asarray(up, np.float64)
    norm = np.linalg.norm(up)
    if not np.isfinite(up).all() or norm < 1e-9:
        raise InputError(f"up {up.tolist()}: expected a finite, non-zero direction")
    z = up / norm
    x = np.asarray(query, np.float64)
    x = x / max(np.linalg.norm(x), 1e-12)
    x = x - (x @ z) * z
    if np.linalg.norm(x) < 1e-3:  # looking along gravity
        x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    x = x / np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z])


def to_model_frame(inputs: dict, up: np.ndarray | None, frame: str) -> dict:
    """``inputs`` (``make_inputs``, camera frame) in the model's ``frame``: unchanged for
    "camera"; for "gravity" the points and the query turned by ``R_model_camera`` =
    :func:`gravity_rotation`, which is added. An ``InputError`` when "gravity" has no up."""
    if frame == "camera":
        return inputs
    if frame not in FRAMES:
        raise InputError(f"frame {frame!r}: expected one of {', '.join(FRAMES)}")
    if up is None:
        raise InputError(
            "a gravity-frame model needs the view's up direction: the frame's T_world_camera, or a "
            "support plane under the clicked object"
        )
    R = gravity_rotation(up, inputs["query"])
    return {
        **inputs,
        "points": (inputs["points"] @ R.T.astype(np.float32)).astype(np.float32),
        "query": (R @ inputs["query"]).astype(np.float32),
        "R_model_camera": R.astype(np.float32),
    }


def from_model_frame(
    grasps: dict[str, np.ndarray], R_model_camera: np.ndarray | None
) -> dict[str, np.ndarray]:
    """Predicted grasps (``wrist_position`` (K, 3), ``wrist_rotation`` (K, 3, 3), ``landmarks``
    (K, 21, 3), ``finger_rotations``) from the model's frame back to the camera frame: each
    turned by R^T about the camera centre (finger rotations are relative to their parents).
    None: the model's frame is the camera frame, nothing changes."""
    if R_model_camera is None:
        return grasps
    R = np.asarray(R_model_camera, np.float64)
    return {
        **grasps,
        "wrist_position": grasps["wrist_position"] @ R,
        "wrist_rotation": R.T @ grasps["wrist_rotation"],
        "landmarks": grasps["landmarks"] @ R,
    }


def up_in_camera(T_world_camera, where: str) -> np.ndarray:
    """World z (up, against gravity) in the camera frame of a rigid ``T_world_camera`` (4, 4)."""
    T = np.asarray(T_world_camera, np.float64) if T_world_camera is not None else None
    if T is None or T.shape != (4, 4) or not np.isfinite(T).all():
        raise InputError(
            f"{where}: T_world_camera: expected a 4x4 rigid transform (the gravity frame needs it)"
        )
    R = T[:3, :3]
    if np.abs(R @ R.T - np.eye(3)).max() > 1e-4 or abs(np.linalg.det(R) - 1) > 1e-4:
        raise InputError(f"{where}: T_world_camera: expected a rotation (orthonormal, det +1)")
    return R[2].copy()


def back_project(depth: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) depth -> float32 coordinates (3, P) of the valid pixels and their flat indices.

    Coordinates stay separate rows (not (P, 3) points): the crop test and the sampling index
    them, and only the few thousand kept points are ever stacked."""
    flat = depth.reshape(-1)
    index = np.flatnonzero(flat > 0)
    z = flat[index].astype(np.float32)
    w = depth.shape[1]
    x = ((index % w).astype(np.float32) - np.float32(K[0, 2])) * (z / np.float32(K[0, 0]))
    y = ((index // w).astype(np.float32) - np.float32(K[1, 2])) * (z / np.float32(K[1, 1]))
    return np.stack([x, y, z]), index


def make_inputs(
    image: np.ndarray,
    depth: np.ndarray,
    K: np.ndarray,
    query_pixel: tuple[int, int],
    params: SampleParams,
    *,
    rng: np.random.Generator,
    where: str,
    projected: tuple[np.ndarray, np.ndarray] | None = None,
) -> dict:
    """Model inputs of one 224 x 224 view: the query point lifted from ``query_pixel`` (u, v),
    which must have valid depth, and the crop of the back-projected depth around it
    (``projected``: the view's ``back_project``, when the caller has it already)."""
    u, v = query_pixel
    z = depth[v, u]
    query = np.array([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z])
    xyz, index = projected if projected is not None else back_project(depth, K)
    if params.radius_m is None:  # the "without crop" ablation: the whole view
        inside = np.arange(len(index))
    else:
        q = query.astype(np.float32)[:, None]
        inside = np.flatnonzero(np.square(xyz - q).sum(0) <= np.float32(params.radius_m**2))
    if len(inside) < params.min_points:
        raise InputError(
            f"{where}: {len(inside)} points within {params.radius_m} m of the query point, "
            f"expected at least {params.min_points}"
        )
    if len(inside) >= params.n_points:  # a uniform subset without replacement
        pick = rng.choice(inside, params.n_points, replace=False, shuffle=False)
    else:
        pick = inside[rng.integers(len(inside), size=params.n_points)]
    colours = image.reshape(-1, 3)[index[pick]].astype(np.float32) / 255.0
    return {
        "image": np.ascontiguousarray(image.transpose(2, 0, 1)),  # uint8
        "points": np.ascontiguousarray(xyz[:, pick].T),
        "colours": colours,
        "query": query.astype(np.float32),
        "query_pixel": np.array([u, v], np.float32),
        "K": K.astype(np.float32),
    }


def roll_entry(entry: dict, angle_rad: float) -> dict:
    """The entry seen by its camera rolled by ``angle_rad`` about its optical axis: the scene,
    the table and the grasp turn together by R = Rz(angle) about the camera centre, so the grasp
    stays where it was on the object. Pixels move by the homography H = K R K⁻¹ (exact for a
    pinhole K; depth is unchanged, since Rz keeps z): the image bilinearly, depth and mask by
    nearest neighbour; what comes from outside the view has no depth. The grasp's wrist
    position and rotation turn by R; the finger rotations are relative to their parents."""
    import cv2

    record = entry["record"]
    K = np.asarray(record["K"], np.float64)
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    H = K @ R @ np.linalg.inv(K)
    size = entry["depth"].shape[::-1]
    warp = lambda a, how: cv2.warpPerspective(a, H, size, flags=how, borderValue=0)
    grasp = dict(record["grasp"])
    grasp["wrist_position"] = (R @ np.asarray(grasp["wrist_position"], np.float64)).tolist()
    grasp["wrist_rotation"] = (R @ np.asarray(grasp["wrist_rotation"], np.float64)).tolist()
    if grasp.get("landmarks") is not None:
        grasp["landmarks"] = (np.asarray(grasp["landmarks"], np.float64) @ R.T).tolist()
    rolled = {**record, "grasp": grasp}
    if record.get("T_world_camera") is not None:  # the rolled camera: x_new = R x, so T R^T
        T = np.asarray(record["T_world_camera"], np.float64).copy()
        T[:3, :3] = T[:3, :3] @ R.T
        rolled["T_world_camera"] = T.tolist()
    return {
        **entry,
        "record": rolled,
        "image": warp(entry["image"], cv2.INTER_LINEAR),
        "depth": warp(entry["depth"], cv2.INTER_NEAREST),
        "mask": warp(entry["mask"].astype(np.uint8), cv2.INTER_NEAREST) > 0,
    }


def augment(entry: dict, params: SampleParams, rng: np.random.Generator) -> dict:
    """The training augmentations of ``params`` applied to a decoded entry (none when off)."""
    if params.roll_deg > 0:
        entry = roll_entry(entry, np.deg2rad(rng.uniform(-params.roll_deg, params.roll_deg)))
    if params.colour_jitter > 0:
        gain = rng.uniform(1 - params.colour_jitter, 1 + params.colour_jitter, 3)
        image = np.clip(entry["image"].astype(np.float32) * gain, 0, 255).astype(np.uint8)
        entry = {**entry, "image": image}
    return entry


def make_sample(entry: dict, params: SampleParams, rng: np.random.Generator) -> dict:
    """Model inputs and the target of one decoded entry (augmented first, :func:`augment`)."""
    entry = augment(entry, params, rng)
    record, depth, mask = entry["record"], entry["depth"], entry["mask"]
    K = np.asarray(record["K"], np.float64)
    where = f"{record.get('key', '?')}"
    projected = back_project(depth, K)
    on_mask = mask.reshape(-1)[projected[1]]  # which of the valid-depth pixels lie on the mask
    flat = projected[1][on_mask]  # their flat indices
    if not len(flat):
        raise InputError(f"{where}: no valid depth on the object mask")
    w = depth.shape[1]
    if params.random_query and params.query == "contact":
        xyz = projected[0][:, on_mask]
        near = contact_pixels(xyz, flat, record["grasp"].get("landmarks"), params.query_contact_m, where)
        v, u = divmod(int(near[rng.integers(len(near))]), w)
    elif params.random_query and params.query == "mask":
        v, u = divmod(int(flat[rng.integers(len(flat))]), w)
    else:  # evaluation, or train.query "click"
        u, v = record["click"]
        if depth[v, u] <= 0:  # the click fell on a hole: the nearest valid mask pixel
            rows, cols = np.divmod(flat, w)
            v, u = divmod(int(flat[np.argmin((rows - v) ** 2 + (cols - u) ** 2)]), w)
    sample = make_inputs(
        entry["image"], depth, K, (int(u), int(v)), params, rng=rng, where=where, projected=projected
    )
    grasp = record["grasp"]
    if params.frame != "camera":
        up = up_in_camera(record.get("T_world_camera"), where)
        sample = to_model_frame(sample, up, params.frame)
        R = sample["R_model_camera"].astype(np.float64)
        grasp = {
            **grasp,
            "wrist_position": R @ np.asarray(grasp["wrist_position"], np.float64),
            "wrist_rotation": R @ np.asarray(grasp["wrist_rotation"], np.float64),
        }
    query = sample["query"].astype(np.float64)
    sample["target"] = grasp_target(grasp, query).astype(np.float32)
    sample["key"] = record["key"]
    for name in ("target", "points", "query"):
        if not np.isfinite(sample[name]).all():
            raise CorruptEntry(f"{where}: non-finite values in the entry's {name} (its grasp or depth)")
    return sample
