"""Stage ``masks``: the object's mask in every frame of every view, from one annotated frame.

1. **Annotation frame.** The first positive prompt picks the frame. Its confident depth is lifted
   to the gravity-aligned world frame. The support is the surface under the clicked point: the
   most common height among the points below it within ``support_radius_m`` of it across
   gravity (table, floor or shelf alike; the most common height of the whole view when too few
   points are near). The object is the connected region standing more than ``above_table_m``
   above the support that holds the positive points (negative points remove regions). GrabCut
   refines the outline.
2. **Propagation** (the default propagator; anything with ``propagate(...)`` plugs in): the
   annotated mask's pixels, lifted through depth and the camera pose, are projected into every
   other frame of every view; points behind the depth observed there (occluded, e.g. by the
   hand) are dropped; the splat is closed and filled, then refined with GrabCut. The object is
   static, so the same 3-D points serve the frames before and after the annotation alike.
   Up to ``OBJECT_POINTS`` of them are written to ``object_points.npy`` (world frame, float32)
   for the stages that need the object where it is hidden.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy import ndimage

from aria2mano.errors import InputError
from aria2mano.io.atomic import atomic_path
from aria2mano.io.recording import Recording
from aria2mano.pipeline.images import read_depth, read_png, write_png
from aria2mano.pipeline.prompts import Prompt
from aria2mano.pipeline.status import Rejected, StageResult
from aria2mano.pipeline.threads import map_in_threads
from aria2mano.pipeline.views import VIEW_LABELS, PinholeView, pinhole_view, pixel_rays

OBJECT_POINTS = 5000  # at most this many of the object's points are kept for later stages


@dataclass(frozen=True)
class MaskParams:
    above_table_m: float = 0.01  # above the support (table, floor, shelf)
    relative_height: float = 0.33
    support_radius_m: float = 0.3  # the support is sought this near the click, across gravity
    min_support_points: int = 200
    click_radius_px: float = 15.0  # a click may miss the object's depth region by this much
    depth_tolerance_m: float = 0.02
    grabcut_iterations: int = 3
    margin_px: int = 12
    # Fewer of the annotated object's pixels with depth than this: the object barely rises out of
    # the support's depth noise (a flat bar or brush lying on a table), so depth outlines a few
    # of its highest pixels and every propagated mask is a speck. The recording is rejected here
    # rather than exported as empty masks.
    min_object_points: int = 20


def window_around(mask: np.ndarray, margin_px: int) -> tuple[slice, slice]:
    """The bounding box of ``mask``'s pixels grown by ``margin_px``, within the image."""
    x, y, w, h = cv2.boundingRect(np.ascontiguousarray(mask).view(np.uint8))  # OpenCV: 10x np.nonzero
    height, width = mask.shape
    return (
        slice(max(y - margin_px, 0), min(y + h + margin_px, height)),
        slice(max(x - margin_px, 0), min(x + w + margin_px, width)),
    )


def grabcut_seed(
    prior: np.ndarray, margin_px: int, window: bool = True
) -> tuple[tuple[slice, slice], np.ndarray]:
    """GrabCut's window and its initial labels for a rough boolean mask: background beyond
    ``margin_px`` of the prior, probably background within it, sure foreground in the prior's
    core (its pixels more than half its largest inner distance from its edge). Computed in the
    window (``window=False``: on the whole frame, then cut; the same labels, at the frame's cost)."""
    k = margin_px
    win = window_around(prior, k)
    part = prior[win] if window else prior
    near = cv2.dilate(part.astype(np.uint8), np.ones((2 * k + 1, 2 * k + 1), np.uint8)) > 0
    gc = np.full(part.shape, cv2.GC_BGD, np.uint8)
    gc[near] = cv2.GC_PR_BGD
    # Only the core is sure foreground and seeds the object's colours; the rest of a rough prior
    # (stereo fattens objects at depth edges) starts as probable background and joins the
    # object only where its colour says so. The window holds every pixel's nearest background
    # pixel (all pixels outside the prior's box are background), so its distances are the frame's.
    inner = ndimage.distance_transform_edt(part)
    gc[inner > 0.5 * inner.max()] = cv2.GC_FGD
    return win, (gc if window else gc[win])


def grabcut(image: np.ndarray, prior: np.ndarray, params: MaskParams, window: bool = True) -> np.ndarray:
    """Refine a rough boolean mask with GrabCut in a window around it (``window``: its initial
    labels computed there too, see :func:`grabcut_seed`)."""
    if not prior.any():
        return prior
    win, sub = grabcut_seed(prior, params.margin_px, window)
    crop = image[win]
    if crop.ndim == 2:
        crop = cv2.cvtColor(crop, cv2.COLOR_GRAY2BGR)
    sub = np.ascontiguousarray(sub)
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    # GrabCut's k-means starts from OpenCV's random generator, one per thread, whose state
    # depends on what ran before: seeded here, a frame's mask depends on the frame alone (on any
    # thread, in a resumed run as in a fresh one).
    cv2.setRNGSeed(0)
    try:
        cv2.grabCut(
            np.ascontiguousarray(crop),
            sub,
            (0, 0, 0, 0),  # rect: unused with GC_INIT_WITH_MASK (OpenCV reads None as this rect)
            bgd,
            fgd,
            params.grabcut_iterations,
            cv2.GC_INIT_WITH_MASK,
        )
    except cv2.error:  # a window without both classes: keep the prior
        return prior
    out = np.zeros_like(prior)
    out[win] = (sub == cv2.GC_FGD) | (sub == cv2.GC_PR_FGD)
    return out if out.any() else prior


CLOSE_PX = 7  # the closing kernel of a splatted mask


def close_and_fill(splat: np.ndarray, window: bool = True) -> np.ndarray:
    """A splatted mask closed (``CLOSE_PX`` square) and its holes filled, computed in the window
    around it: its box grown by a closing kernel and a pixel, so the dilation stays clear of the
    window's edge and a ring of background surrounds it (``window=False``: on the whole frame,
    the same mask at the frame's cost)."""
    out = np.zeros_like(splat)
    win = window_around(splat, CLOSE_PX + 1) if window else (slice(None), slice(None))
    kernel = np.ones((CLOSE_PX, CLOSE_PX), np.uint8)
    closed = cv2.morphologyEx(splat[win].astype(np.uint8), cv2.MORPH_CLOSE, kernel) > 0
    out[win] = ndimage.binary_fill_holes(closed)
    return out


def world_points(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray) -> np.ndarray:
    """(H, W, 3) world points of every pixel (meaningless where depth is 0)."""
    p = pixel_rays(K, depth.shape[1], depth.shape[0]) * depth[..., None]
    return p @ T_world_camera[:3, :3].T + T_world_camera[:3, 3]


def _most_common_height(z: np.ndarray) -> float:
    """The height most points lie at (5 mm bins, refined by the median within 1 cm)."""
    hist, edges = np.histogram(z, bins=np.arange(z.min(), z.max() + 0.01, 0.005))
    return float(np.median(z[np.abs(z - edges[np.argmax(hist)] - 0.0025) < 0.01]))


def support_height(
    world: np.ndarray, valid: np.ndarray, click: np.ndarray | None, params: MaskParams
) -> float:
    """The height (world z, up) of the surface the clicked object stands on: the most common
    height of the points below the clicked point and within ``support_radius_m`` of it across
    gravity; the whole view's most common height without a click or with too few such points."""
    z = world[..., 2]
    if click is not None:
        u, v = (round(float(c)) for c in click)
        ys, xs = np.nonzero(valid)
        if len(ys):
            nearest = np.argmin((xs - u) ** 2 + (ys - v) ** 2)  # the click may fall on a hole
            at = world[ys[nearest], xs[nearest]]
            across = np.linalg.norm(world[..., :2] - at[:2], axis=-1)
            near = valid & (across < params.support_radius_m) & (z < at[2] - params.above_table_m)
            if near.sum() >= params.min_support_points:
                return _most_common_height(z[near])
    return _most_common_height(z[valid])


def annotate(
    image: np.ndarray,
    depth: np.ndarray,
    K: np.ndarray,
    T_world_camera: np.ndarray,
    positive: np.ndarray,
    *,
    negative: np.ndarray,
    params: MaskParams,
) -> np.ndarray:
    """The object's mask in the annotation frame from clicked pixels (P, 2) in this view."""
    valid = depth > 0
    if not valid.any():
        return np.zeros(depth.shape, bool)
    world = world_points(depth, K, T_world_camera)
    z = world[..., 2]
    table = support_height(world, valid, positive[0] if len(positive) else None, params)
    above = valid & (z > table + params.above_table_m)
    # Measured depth is sparse where a coarser camera was splatted in: close the gaps.
    above = cv2.morphologyEx(above.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8)) > 0
    regions, _ = ndimage.label(above)
    dist, (iy, ix) = ndimage.distance_transform_edt(regions == 0, return_indices=True)

    def region_at(uv: np.ndarray) -> int:
        u, v = (round(float(c)) for c in uv)
        if not (0 <= v < depth.shape[0] and 0 <= u < depth.shape[1]) or dist[v, u] > params.click_radius_px:
            return 0
        return int(regions[iy[v, u], ix[v, u]])

    keep = {region_at(p) for p in positive} - {0}
    keep -= {region_at(p) for p in negative}
    mask = np.isin(regions, list(keep)) if keep else np.zeros(depth.shape, bool)
    if mask.any():
        # Stereo smears an object's depth onto the table beside it at a fraction of its height:
        # keep what stands higher than a third of the object (never less than the threshold).
        height = z[mask] - table
        mask &= z - table > max(
            params.above_table_m, params.relative_height * float(np.percentile(height, 95))
        )
        mask = ndimage.binary_fill_holes(
            cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8)) > 0
        )
    return grabcut(image, mask, params)


def propagate(
    points_world: np.ndarray,
    view: PinholeView,
    T_world_camera: np.ndarray,
    depth: np.ndarray,
    image: np.ndarray,
    *,
    params: MaskParams,
    window: bool = True,
) -> np.ndarray:
    """The object's mask in another frame: visible projected points, closed, filled, refined
    (``window=False``: the closing, filling and GrabCut's labels on the whole frame, as before
    they were windowed; the same mask, about 7 times slower on a 1408 px view)."""
    T_camera_world = np.linalg.inv(T_world_camera)
    p = points_world @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]
    z = p[:, 2]
    front = z > 1e-3
    uv = p[front, :2] / z[front, None] * np.diag(view.K)[:2] + view.K[:2, 2]
    ui, vi, z = np.round(uv[:, 0]).astype(int), np.round(uv[:, 1]).astype(int), z[front]
    inside = (ui >= 0) & (vi >= 0) & (ui < view.width) & (vi < view.height)
    ui, vi, z = ui[inside], vi[inside], z[inside]
    observed = depth[vi, ui]
    visible = (observed <= 0) | (z <= observed + params.depth_tolerance_m)
    splat = np.zeros((view.height, view.width), bool)
    splat[vi[visible], ui[visible]] = True
    if splat.sum() < 10:
        return np.zeros_like(splat)
    filled = close_and_fill(splat, window)
    # GrabCut needs colour: on gray frames it trades the geometric outline for worse ones.
    return grabcut(image, filled, params, window) if image.ndim == 3 else filled


def check_object_region(mask: np.ndarray, depth: np.ndarray, params: MaskParams) -> None:
    """Reject an annotation mask that cannot outline the object in other frames: none at all, or
    fewer than ``min_object_points`` of its pixels with measured depth (the 3-D points that
    propagation projects into every other frame)."""
    if not mask.any():
        raise Rejected("empty_mask", "no object region at the positive prompt in the annotation frame")
    n = int((mask & (depth > 0)).sum())
    if n < params.min_object_points:
        raise Rejected(
            "tiny_mask",
            f"only {n} pixels of the object at the positive prompt have depth (expected at least "
            f"{params.min_object_points}): it stands too little above its support "
            f"(> {params.above_table_m * 1000:.0f} mm) for the depth to outline it",
        )


def _to_view(view: PinholeView, prompts: list[Prompt]) -> np.ndarray:
    return view.from_raw(np.array([[p.u, p.v] for p in prompts]))


def run_masks(
    rec: Recording,
    folder: Path,
    depth_dir: Path,
    prompts: list[Prompt],
    params: MaskParams,
    *,
    threads: int = 1,
) -> StageResult:
    """The stage on one recording, the propagation to its frames on ``threads`` threads."""
    positive = [p for p in prompts if p.positive]
    anchor = positive[0]
    if anchor.camera not in VIEW_LABELS:
        raise InputError(f"prompts: camera {anchor.camera!r}: annotate one of {', '.join(VIEW_LABELS)}")
    traj = rec.trajectory()
    views = {label: pinhole_view(rec.cameras[label]) for label in VIEW_LABELS if label in rec.cameras}
    view = views[anchor.camera]
    k_ann = int(np.flatnonzero(view.stream.timestamps_ns == anchor.timestamp_ns)[0])
    same = [p for p in prompts if p.camera == anchor.camera and p.timestamp_ns == anchor.timestamp_ns]
    T_ann = traj.at(anchor.timestamp_ns)[0] @ view.T_device_camera
    depth_ann = read_depth(depth_dir / view.label / f"{anchor.timestamp_ns}.depth.png")
    # Only measured depth outlines the object: filled pixels beside it carry its depth.
    depth_ann[read_png(depth_dir / view.label / f"{anchor.timestamp_ns}.conf.png") == 0] = 0.0
    mask_ann = annotate(
        view.image(k_ann),
        depth_ann,
        view.K,
        T_ann,
        _to_view(view, [p for p in same if p.positive]),
        negative=_to_view(view, [p for p in same if not p.positive]),
        params=params,
    )
    check_object_region(mask_ann, depth_ann, params)
    points = world_points(depth_ann, view.K, T_ann)[mask_ann & (depth_ann > 0)]
    result = StageResult()
    # The object's surface points (world frame): later stages project them where the object is
    # hidden (the grasp frame, when the hand covers a small object).
    keep = np.random.default_rng(0).permutation(len(points))[:OBJECT_POINTS]
    with atomic_path(folder / "object_points.npy") as tmp, open(tmp, "wb") as f:
        np.save(f, points[np.sort(keep)].astype(np.float32))
    result.outputs.append(folder / "object_points.npy")
    frames = [(v, k) for v in views.values() for k in range(len(v.stream.timestamps_ns))]
    poses = {v.label: traj.at(v.stream.timestamps_ns) @ v.T_device_camera for v in views.values()}

    def frame(item: tuple[PinholeView, int]) -> Path:
        v, k = item
        t_ns = v.stream.timestamps_ns[k]
        if v is view and k == k_ann:
            mask = mask_ann
        else:
            depth = read_depth(depth_dir / v.label / f"{t_ns}.depth.png")
            mask = propagate(points, v, poses[v.label][k], depth, v.image(k), params=params)
        return write_png(folder / v.label / f"{t_ns}.mask.png", mask.astype(np.uint8) * 255)

    result.outputs += map_in_threads(frame, frames, threads)
    return result
