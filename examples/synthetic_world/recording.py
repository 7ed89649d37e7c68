"""One synthetic Aria-style recording of a right hand grasping a bench object.

Timeline (device clock, ``fps`` frames per second for every camera):
  look  ``look_s``  the head looks around the target; no hand in the scene
  reach ``reach_s`` the hand comes in from below the head, reaches a pre-grasp 4 cm back from
                    the grasp and closes onto it (fingers close over the last 40 %)
  hold  ``hold_s``  the hand holds the physics-verified grasp still
The grasp frame of the ground truth is the middle of the hold.

Written: the extracted-recording folder (docs/formats.md §4) and, separately, the ground truth
(docs/formats.md §4a) that the pipeline never reads.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
import trimesh
from capture import RigRenderer, rig
from scene import scene_model
from scipy import ndimage
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation, Slerp

from aria2mano.hand.landmarks import OPENPOSE_FROM_ARIA
from aria2mano.io.mps import HandTracking, Trajectory, write_hand_tracking, write_trajectory
from aria2mano.io.recording import write_recording_json
from aria2mesh.io.atomic import write_json
from aria2mesh.io.canonical_hand import load_canonical_hand
from aria2mesh.io.grasps import Grasps, read_grasps, write_grasps
from aria2mesh.sim.lbs import pose_hand
from aria2mesh.sim.render import look_at

T0_NS = 1_000_000_000  # first frame on the device clock
LABEL_TARGET, LABEL_HAND = 1, 2


@dataclass(frozen=True)
class RecordingConfig:
    fps: float = 10.0
    look_s: float = 20.0
    reach_s: float = 1.5
    hold_s: float = 1.0
    camera_model: str = "fisheye624"  # or "pinhole"
    rgb_size: tuple[int, int] = (1008, 756)
    gray_size: tuple[int, int] = (512, 512)
    landmark_noise_m: float = 0.003  # per landmark, per frame
    drift_noise_m: float = 0.002  # slowly varying offset of the whole hand, at most this per axis
    dropout_rate: float = 0.03  # chance per frame that a 1-3 frame dropout starts
    head_distance_m: float = 0.38 * 2**0.5  # from the target, on average over the look-around
    head_elevation_deg: float = 45.0  # above the table, seen from the target
    head_azimuth_deg: float = 0.0  # from the side the hand comes from
    seed: int = 0

    @classmethod
    def from_json(cls, doc: dict) -> RecordingConfig:
        """The inverse of ``asdict`` after a JSON round trip (sizes come back as lists)."""
        sizes = {k: tuple(doc[k]) for k in ("rgb_size", "gray_size")}
        return cls(**{**doc, **sizes})


def _smooth(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile on [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s * s)


class HeadPath:
    """Device poses T_world_device(t): a head ``cfg.head_distance_m`` from the target (0.54 m by
    default) at ``cfg.head_elevation_deg``, looking around it, then settling while the hand works."""

    def __init__(
        self,
        target: np.ndarray,
        azimuth: float,
        T_device_rgb: np.ndarray,
        cfg: RecordingConfig,
        rng: np.random.Generator,
    ) -> None:
        self.target, self.azimuth, self.cfg = target, azimuth, cfg
        self.T_rgb_device = np.linalg.inv(T_device_rgb)
        self.phase = rng.uniform(0, 2 * np.pi, size=6)

    def amplitude(self, t: np.ndarray) -> np.ndarray:
        settle = _smooth((t - self.cfg.look_s + 1.0) / 2.0)
        return 1.0 - 0.75 * settle

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(t)
        a, ph = self.amplitude(t), self.phase
        el = np.deg2rad(self.cfg.head_elevation_deg)
        radius, up = self.cfg.head_distance_m * np.cos(el), self.cfg.head_distance_m * np.sin(el)
        phi = self.azimuth + a * 0.35 * np.sin(2 * np.pi * t / 9.0 + ph[0])
        dist = radius + a * 0.04 * np.sin(2 * np.pi * t / 5.0 + ph[1])
        height = up + a * 0.05 * np.sin(2 * np.pi * t / 7.0 + ph[2])
        eye = self.target + np.stack([dist * np.cos(phi), dist * np.sin(phi), height], -1)
        gaze = self.target + a[:, None] * np.stack(
            [
                0.08 * np.sin(2 * np.pi * t / 6.0 + ph[3]),
                0.08 * np.cos(2 * np.pi * t / 8.0 + ph[4]),
                0.02 * np.sin(2 * np.pi * t / 4.0),
            ],
            -1,
        )
        roll = np.deg2rad(3.0) * np.sin(2 * np.pi * t / 5.5 + ph[5])
        out = np.empty((len(t), 4, 4))
        for k in range(len(t)):
            T_world_rgb = look_at(eye[k], gaze[k])
            T_world_rgb[:3, :3] = T_world_rgb[:3, :3] @ Rotation.from_euler("z", roll[k]).as_matrix()
            out[k] = T_world_rgb @ self.T_rgb_device
        return out


def choose_grasp(hand, oracle: Grasps, target: str, distractors: list[trimesh.Trimesh], rank: int = 0) -> int:
    """Index of the target's oracle grasp whose hand keeps the ``rank``-th largest clearance
    from the other objects (the grasp is verified alone on the table; here it must not touch
    them), ``rank`` taken modulo the target's grasp count."""
    rows = np.flatnonzero(oracle.object_id == target)
    if len(rows) == 0:
        raise ValueError(f"no oracle grasp for {target}")
    if not distractors:
        return int(rows[rank % len(rows)])
    g = oracle.subset(rows)
    posed = pose_hand(hand, g.wrist_rotation, g.finger_rotations, g.wrist_position)
    tree = cKDTree(np.concatenate([m.sample(4000, seed=0) for m in distractors]))
    clearance = np.array([tree.query(v)[0].min() for v in posed.vertices])
    return int(rows[np.argsort(-clearance, kind="stable")[rank % len(rows)]])


def _hand_motion(grasp: Grasps, k: int, start: np.ndarray, obj_centre: np.ndarray, s: np.ndarray):
    """Wrist positions, rotations and local finger rotations along the reach, s in [0, 1]."""
    wrist, rot, fingers = grasp.wrist_position[k], grasp.wrist_rotation[k], grasp.finger_rotations[k]
    back = wrist - obj_centre
    pre = wrist + 0.04 * back / np.linalg.norm(back)
    s1 = _smooth(s / 0.75)
    s2 = _smooth((s - 0.75) / 0.25)
    pos = start + s1[:, None] * (pre - start) + s2[:, None] * (wrist - pre)
    r_grasp = Rotation.from_matrix(rot)
    r_start = r_grasp * Rotation.from_euler("x", 30, degrees=True)
    wrist_rot = Slerp([0, 1], Rotation.concatenate([r_start, r_grasp]))(s1).as_matrix()
    close = 0.15 + 0.85 * _smooth((s - 0.6) / 0.4)
    rv = Rotation.from_matrix(fingers).as_rotvec()  # (15, 3)
    local = Rotation.from_rotvec((close[:, None, None] * rv[None]).reshape(-1, 3)).as_matrix()
    return pos, wrist_rot, local.reshape(len(s), 15, 3, 3)


def aria_landmarks(openpose: np.ndarray) -> np.ndarray:
    """(..., 21, 3) OpenPose -> Aria-21; the palm centre (20) is the mean of the wrist and MCPs."""
    out = np.empty_like(openpose)
    out[..., :20, :] = openpose[..., list(OPENPOSE_FROM_ARIA), :]
    out[..., 20, :] = openpose[..., [0, 5, 9, 13, 17], :].mean(-2)
    return out


def _dropouts(n: int, rate: float, rng: np.random.Generator) -> np.ndarray:
    drop = np.zeros(n, bool)
    k = 0
    while k < n:
        if rng.random() < rate:
            length = int(rng.integers(1, 4))
            drop[k : k + length] = True
            k += length
        k += 1
    return drop


def _write_image(path: Path, image: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    bgr = cv2.cvtColor(image, cv2.COLOR_RGB2BGR) if image.ndim == 3 else image
    params = [cv2.IMWRITE_JPEG_QUALITY, 95] if path.suffix == ".jpg" else []
    ok, buf = cv2.imencode(path.suffix, bgr, params)
    assert ok
    path.write_bytes(buf.tobytes())


def make_recording(
    bench: Path,
    scene: str,
    target: str,
    out: Path,
    gt_out: Path,
    cfg: RecordingConfig,
    prompts_out: Path | None = None,
    grasp_rank: int = 0,
    rec_id: str | None = None,
) -> dict:
    """Render and write one recording and its annotator prompt (``prompts_out``, default a
    ``prompts`` folder next to ``out``); returns its ground-truth summary. The hand takes the
    target's ``grasp_rank``-th grasp (:func:`choose_grasp`); ``rec_id`` defaults to
    ``syn_<scene>_<target>``."""
    prompts_out = prompts_out or out.parent / "prompts"
    t_start = time.perf_counter()
    rng = np.random.default_rng([cfg.seed, int.from_bytes(f"{scene}/{target}".encode()[:8], "little")])
    doc = json.loads((bench / "bench.json").read_text())
    objs = [o for o in doc["objects"] if o["scene"] == scene]
    scene_dir = Path(objs[0]["asset"]).parent.parent
    hand = load_canonical_hand(bench / "hand.npz")
    oracle = read_grasps(bench / "oracle.grasps.npz")
    meshes = {}
    for o in objs:
        mesh = trimesh.load(Path(o["asset"]) / "visual.obj", force="mesh")
        mesh.apply_transform(np.array(o["T_world_object"]))
        meshes[o["name"]] = mesh
    k = choose_grasp(hand, oracle, target, [m for n, m in meshes.items() if n != target], grasp_rank)
    target_mesh = meshes[target]
    centre = target_mesh.bounds.mean(0)

    rec_id = rec_id or f"syn_{scene}_{target}".replace(".", "-")
    rec_dir, gt_dir = out / rec_id, gt_out / rec_id
    model, names, surroundings = scene_model(scene_dir, hand["rest_vertices"], hand["faces"], rec_id)
    body_order = [target, "hand", *[n for n in names if n != target]]
    cams = rig(cfg.camera_model, cfg.rgb_size, cfg.gray_size)

    n = round(cfg.fps * (cfg.look_s + cfg.reach_s + cfg.hold_s))
    t_s = np.arange(n) / cfg.fps
    t_ns = T0_NS + np.round(t_s * 1e9).astype(np.int64)
    wrist = oracle.wrist_position[k]
    horizontal = (wrist - centre)[:2]
    # The person stands on the side the hand comes from; a grasp from straight above faces -y.
    azimuth = -np.pi / 2
    if np.linalg.norm(horizontal) > 0.02:
        azimuth = float(np.arctan2(horizontal[1], horizontal[0]))
    azimuth += np.deg2rad(cfg.head_azimuth_deg)
    head = HeadPath(centre, azimuth, cams["camera-rgb"].T_device_camera, cfg, rng)
    T_world_device = head(t_s)

    # Hand: absent during the look, then reach and hold.
    reach0 = cfg.look_s
    s = np.clip((t_s - reach0) / cfg.reach_s, 0, 1)
    present = t_s >= reach0
    eye = T_world_device[:, :3, 3]
    forward = T_world_device[:, :3, 2] * [1, 1, 0]
    forward /= np.linalg.norm(forward, axis=1, keepdims=True)
    i0 = int(np.argmax(present))
    start = eye[i0] - 0.15 * forward[i0] + [0, 0, -0.30] + 0.12 * T_world_device[i0, :3, 0]
    pos, rot, local = _hand_motion(oracle, k, start, centre, s)
    posed = pose_hand(hand, rot, local, pos)
    hold_start = int(np.argmax(t_s >= reach0 + cfg.reach_s - 1e-9))
    grasp_index = (hold_start + n - 1) // 2

    renderer = RigRenderer(model, body_order, cams)
    t_render = time.perf_counter()
    counts = {label: 0 for label in cams}
    target_area = np.zeros(n)
    try:
        for f in range(n):
            if present[f]:
                renderer.set_hand(posed.vertices[f])
            for label in cams:
                shot = renderer.render(label, T_world_device[f], bool(present[f]))
                ext = "jpg" if label == "camera-rgb" else "png"
                _write_image(rec_dir / "cameras" / label / f"{t_ns[f]}.{ext}", shot.image)
                depth_mm = np.clip(np.round(shot.depth * 1000), 0, 65535).astype(np.uint16)
                _write_image(gt_dir / "depth" / label / f"{t_ns[f]}.png", depth_mm)
                _write_image(gt_dir / "labels" / label / f"{t_ns[f]}.png", shot.labels)
                counts[label] += 1
                if label == "camera-rgb":
                    target_area[f] = (shot.labels == LABEL_TARGET).sum()
    finally:
        renderer.close()
    render_s = time.perf_counter() - t_render

    # Hand tracking: true landmarks in the device frame, tracked while the hand is in view.
    T_device_world = np.linalg.inv(T_world_device)
    lm_world = posed.landmarks  # (n, 21, 3) OpenPose
    lm_dev = np.einsum("nij,nkj->nki", T_device_world[:, :3, :3], lm_world) + T_device_world[:, None, :3, 3]
    in_view = np.zeros(n, bool)
    for cam in cams.values():
        p_cam = (lm_dev - cam.T_device_camera[:3, 3]) @ cam.T_device_camera[:3, :3]
        uv, front = cam.project(p_cam)
        in_view |= (front & cam.in_image(uv)).sum(1) >= 15
    tracked = present & in_view
    T_device_wrist = np.tile(np.eye(4), (n, 2, 1, 1))
    T_device_wrist[:, 1, :3, :3] = T_device_world[:, :3, :3] @ rot
    T_device_wrist[:, 1, :3, 3] = lm_dev[:, 0]
    aria_true = aria_landmarks(lm_dev)
    drift = np.cumsum(rng.normal(0, cfg.drift_noise_m * 0.3, (n, 1, 3)), axis=0)
    drift = np.clip(drift, -cfg.drift_noise_m, cfg.drift_noise_m)
    aria_noisy = aria_true + drift + rng.normal(0, cfg.landmark_noise_m, aria_true.shape)
    observed = tracked & ~_dropouts(n, cfg.dropout_rate, rng)

    def tracking(lms: np.ndarray, seen: np.ndarray, conf: np.ndarray) -> HandTracking:
        both = np.full((n, 2, 21, 3), np.nan)
        both[:, 1] = lms
        c = np.full((n, 2), -1.0)
        c[:, 1] = np.where(seen, conf, -1.0)
        return HandTracking(t_ns, c, both, T_device_wrist, 2)

    conf = rng.uniform(0.85, 0.99, n)
    write_hand_tracking(
        rec_dir / "hand_tracking" / "hand_tracking_results.csv", tracking(aria_noisy, observed, conf)
    )
    write_hand_tracking(gt_dir / "hand_tracking_noise_free.csv", tracking(aria_true, tracked, np.ones(n)))
    t_traj = np.arange(-0.05, t_s[-1] + 0.05 + 1e-9, 0.01)
    write_trajectory(
        rec_dir / "slam" / "closed_loop_trajectory.csv",
        Trajectory(T0_NS + np.round(t_traj * 1e9).astype(np.int64), head(t_traj)),
    )

    for label, cam in cams.items():
        write_json(rec_dir / "calibration" / f"{label}.json", cam.to_json())
    write_recording_json(
        rec_dir,
        {
            "id": rec_id,
            "device": "synthetic",
            "location": f"synthetic_{scene}",
            "tags": ["synthetic", scene],
            "cameras": [
                {
                    "label": label,
                    "kind": "rgb" if label == "camera-rgb" else "gray",
                    "calibration": f"calibration/{label}.json",
                    "frames": f"cameras/{label}",
                    "count": counts[label],
                }
                for label in cams
            ],
            "stereo_pairs": [["slam-front-left", "slam-front-right"]],
            "trajectory": "slam/closed_loop_trajectory.csv",
            "hand_tracking": "hand_tracking/hand_tracking_results.csv",
            "source": {"vrs": None, "vrs_sha256": None, "mps": None},
            "seed": cfg.seed,
            "created_by": "examples/synthetic_world",
        },
    )

    # The annotator's click (what a person gives in the review app): the middle of the target in
    # the look-around frame that shows most of it, after the first two seconds.
    early = np.arange(n) < i0
    early[: min(int(2 * cfg.fps), i0 - 1)] = False
    k_ann = int(np.flatnonzero(early)[np.argmax(target_area[early])])
    labels = cv2.imread(str(gt_dir / "labels" / "camera-rgb" / f"{t_ns[k_ann]}.png"), cv2.IMREAD_UNCHANGED)
    inner = ndimage.distance_transform_edt(labels == LABEL_TARGET)
    v, u = np.unravel_index(int(np.argmax(inner)), inner.shape)
    prompts = {
        "format": "hug.stage_status",
        "version": 1,
        "part": "prompts",
        "object_id": target,
        "points": [
            {
                "camera": "camera-rgb",
                "timestamp_ns": int(t_ns[k_ann]),
                "u": int(u),
                "v": int(v),
                "positive": True,
            }
        ],
    }
    write_json(prompts_out / f"{rec_id}.json", prompts)

    # Ground truth.
    one = oracle.subset(np.array([k]))
    one.extra = {"source": "oracle synthesiser", "recording": rec_id}
    write_grasps(one, gt_dir / "grasp.grasps.npz")
    shown = np.flatnonzero(present)
    poses = Grasps(
        pos[shown],
        rot[shown],
        local[shown],
        lm_world[shown],
        "world",
        hand.checksum,
        hand.side,
        object_id=np.array([target] * len(shown)),
        view_id=np.array([str(t) for t in t_ns[shown]]),
        seed=cfg.seed,
    )
    write_grasps(poses, gt_dir / "hand_poses.grasps.npz")
    summary = {
        "format": "hug.synthetic_gt",
        "version": 1,
        "recording": rec_id,
        "scene": scene,
        "target": target,
        "bench": str(bench.resolve()),
        "objects": [
            {
                "object_id": o["name"],
                "asset": o["asset"],
                "T_world_object": o["T_world_object"],
                "label": body_order.index(o["name"]) + 1,
            }
            for o in objs
        ],
        "labels": {
            "0": "background and table",
            "1": "target",
            "2": "hand",
            "3+": "other objects (see objects)",
        },
        "grasp_frame_index": grasp_index,
        "grasp_timestamp_ns": int(t_ns[grasp_index]),
        "hold_frames": [hold_start, n - 1],
        "hand_present_frames": [i0, n - 1],
        "tracked_frames": int(tracked.sum()),
        "observed_frames": int(observed.sum()),
        "oracle_grasp_row": k,
        "frames": n,
        "annotation_frame_index": k_ann,
        "config": asdict(cfg),
        "surroundings": surroundings.to_json(),
        "timings_s": {"total": time.perf_counter() - t_start, "render": render_s},
    }
    write_json(gt_dir / "gt.json", summary)
    return summary
