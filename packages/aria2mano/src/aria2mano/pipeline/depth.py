"""Stage ``depth``: metric depth and confidence in every pinhole view from the front stereo pair.

First the pair's rectified rows are checked on a few frames, and the right camera's rotation
refined when they are more than ``self_check_max_px`` apart; then its disparities are checked
against points triangulated from the head's motion (the trajectory's poses of those frames), and
its turn about the vertical refined when they are more than ``self_check_max_px`` off
(``depth/selfcheck.py``). The status records each before and after under
``measurements.stereo_self_check`` and warns when one stays above that or cannot be measured.

Per frame: rectify and match the two front cameras (OpenCV SGBM by default, pluggable; views
wider than ``max_match_width_px`` matched at the power-of-two reduction that brings them under
it), keep the disparities that pass the left-right check, lift them to 3-D points, z-buffer them
into each view (the RGB camera and the left front camera) and fill the gaps between splatted
points by nearest-neighbour within ``fill_px`` (a distance transform), or within the spacing of
the splatted points where a view is finer than the matching. ``conf`` marks the measured
pixels (passed the left-right check), before filling: filling carries an object's depth a few
pixels onto the background beside it, where the other camera could not see.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from aria2mano.depth.selfcheck import SelfCheckParams, self_check
from aria2mano.depth.stereo import Matcher, RectifiedPair, rectify, scaled_K, stereo_depth
from aria2mano.io.atomic import write_json
from aria2mano.io.recording import Recording
from aria2mano.pipeline.images import write_depth, write_png
from aria2mano.pipeline.status import Rejected, StageResult
from aria2mano.pipeline.threads import map_in_threads
from aria2mano.pipeline.views import (
    VIEW_LABELS,
    PinholeView,
    fill_holes,
    pinhole_view,
    pixel_rays,
    splat_depth,
)


@dataclass(frozen=True)
class DepthParams:
    min_depth_m: float = 0.2  # sets the disparity search range
    max_depth_m: float = 3.0
    fill_px: float = 4.0
    max_match_width_px: int = 640  # wider rectified views are matched at 1/2, 1/4 ... (Aria's 912 px: 1/2)
    min_confident_fraction: float = 0.05  # below this in every frame: no usable depth
    self_check_frames: int = 6  # frames whose rows the stereo self-check measures (0: no check)
    self_check_max_px: float = 0.3  # residual row offset above which the pair is refined, and
    # the status warns when refining does not bring it under


def run_depth(
    rec: Recording, folder: Path, params: DepthParams, matcher: Matcher | None = None, threads: int = 1
) -> StageResult:
    """The stage on one recording, its frames on ``threads`` threads (the same files for any
    number; a plugged ``matcher`` must then be callable from several threads at once)."""
    if not rec.stereo_pairs:
        raise Rejected("no_stereo_pair", "recording.json lists no stereo pair")
    left, right = (rec.cameras[label] for label in rec.stereo_pairs[0])
    result = StageResult()
    if params.self_check_frames > 0:
        pair = _checked_pair(rec, left, right, params, result)
    else:
        pair = rectify(left.camera, right.camera, min_depth_m=params.min_depth_m)
    views = [pinhole_view(rec.cameras[label]) for label in VIEW_LABELS if label in rec.cameras]
    into_views = DepthInViews(pair, views, params, matcher)
    for view in views:
        result.outputs.append(write_json(folder / view.label / "camera.json", view.to_json(), sort_keys=True))

    def frame(k: int) -> tuple[list[Path], float]:
        """Frame k's depth and confidence PNGs, and the largest fraction of a view with depth."""
        t_ns = left.timestamps_ns[k]
        # The right frame closest in time (the pair is captured together on Aria), and the
        # views' frames within 20 ms.
        j = int(np.argmin(np.abs(right.timestamps_ns - t_ns)))
        stamps = {}
        for view in views:
            i = int(np.argmin(np.abs(view.stream.timestamps_ns - t_ns)))
            if abs(int(view.stream.timestamps_ns[i]) - int(t_ns)) <= 20_000_000:
                stamps[view.label] = view.stream.timestamps_ns[i]
        maps = into_views(left.image(k), right.image(j), set(stamps))
        outputs, best = [], 0.0
        for label, (filled, measured) in maps.items():
            best = max(best, float((filled > 0).mean()))
            outputs.append(write_depth(folder / label / f"{stamps[label]}.depth.png", filled))
            conf = (measured > 0).astype(np.uint8) * 255  # measured here, before the fill
            outputs.append(write_png(folder / label / f"{stamps[label]}.conf.png", conf))
        return outputs, best

    best = 0.0
    for outputs, coverage in map_in_threads(frame, range(len(left.timestamps_ns)), threads):
        result.outputs += outputs
        best = max(best, coverage)
    if best < params.min_confident_fraction:
        raise Rejected("no_confident_depth", f"at most {best:.1%} of a view has confident depth")
    return result


class DepthInViews:
    """One stereo frame's depth in each view: match the pair (at the reduction
    :func:`match_scale` picks), lift the disparities that pass the left-right check to
    device-frame points, z-buffer them into each view and fill the gaps between them with
    ``fill`` (``fill_holes``; a benchmark passes the exact transform it replaced)."""

    def __init__(
        self,
        pair: RectifiedPair,
        views: list[PinholeView],
        params: DepthParams,
        matcher: Matcher | None = None,
        fill=fill_holes,
    ) -> None:
        self.pair, self.views, self.params, self.fill = pair, views, params, fill
        self.scale = match_scale(pair.width, params.max_match_width_px)
        self.matcher = matcher  # None: stereo_depth's SGBM over the pair's disparity range
        K = scaled_K(pair.K, self.scale)
        self.rays = pixel_rays(K, pair.width // self.scale, pair.height // self.scale)
        # Splatted points lie about f_view / f_match pixels apart in a view: fill at least that gap.
        self.fill_px = {v.label: max(params.fill_px, 0.75 * v.K[0, 0] / K[0, 0]) for v in views}

    def __call__(
        self, left: np.ndarray, right: np.ndarray, labels: set[str] | None = None
    ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """label -> (filled, measured) depth maps (metres, 0 = none) of the views in ``labels``
        (all by default), from raw left and right images."""
        p = self.params
        depth, ok = stereo_depth(self.pair, left, right, self.matcher, self.scale)
        ok &= (depth > p.min_depth_m) & (depth < p.max_depth_m)
        R, t = self.pair.T_device_rect[:3, :3], self.pair.T_device_rect[:3, 3]
        points = (self.rays[ok] * depth[ok][:, None]) @ R.T + t
        out = {}
        for view in self.views:
            if labels is None or view.label in labels:
                measured = splat_depth(points, view)
                out[view.label] = self.fill(measured, self.fill_px[view.label]), measured
        return out


def _checked_pair(rec: Recording, left, right, params: DepthParams, result: StageResult) -> RectifiedPair:
    """The stereo self-check on ``self_check_frames`` frames spread over the recording, with
    the trajectory's device poses at those frames."""
    count = len(left.timestamps_ns)
    picks = np.unique(np.linspace(0, count - 1, min(count, params.self_check_frames)).round().astype(int))
    frames = []
    for k in picks:
        j = int(np.argmin(np.abs(right.timestamps_ns - left.timestamps_ns[k])))
        frames.append((left.image(int(k)), right.image(j)))
    poses = rec.trajectory().at(left.timestamps_ns[picks])
    check_params = SelfCheckParams(threshold_px=params.self_check_max_px)
    pair, check = self_check(
        left.camera, right.camera, frames, params.min_depth_m, params=check_params, T_world_device=poses
    )
    result.measurements["stereo_self_check"] = check.to_json()
    if check.residual_before_px is None:
        result.warnings.append(
            f"stereo self-check: {check.matches} feature matches, too few to check that the pair's rows align"
        )
    elif check.residual_after_px is None or check.residual_after_px > params.self_check_max_px:
        after = "unmeasured" if check.residual_after_px is None else f"{check.residual_after_px:.2f} px"
        result.warnings.append(
            f"stereo self-check: rows off by {check.residual_before_px:.2f} px, {after} after refining the "
            f"right camera's rotation (expected under {params.self_check_max_px} px): depth may be biased"
        )
    offset, after = check.disparity_offset_before_px, check.disparity_offset_after_px
    if offset is None:
        result.warnings.append(
            f"stereo metric check: {check.metric_points} static points triangulated from the head's motion, "
            "too few to check the pair's disparities (the head barely moved?): depth may be biased"
        )
    elif after is None or abs(after) > params.self_check_max_px:
        measured = "unmeasured" if after is None else f"{after:+.2f} px"
        result.warnings.append(
            f"stereo metric check: disparities off by {offset:+.2f} px, {measured} after refining the right "
            f"camera's turn about the vertical (expected under {params.self_check_max_px} px): "
            "depth may be biased"
        )
    return pair


def match_scale(width_px: int, max_width_px: int) -> int:
    """The power of two by which a rectified view ``width_px`` wide is reduced for matching."""
    scale = 1
    while width_px / scale > max_width_px:
        scale *= 2
    return scale


def depth_params_json(params: DepthParams) -> dict:
    return asdict(params)
