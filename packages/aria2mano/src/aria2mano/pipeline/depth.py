"""Stage ``depth``: metric depth and confidence in every pinhole view from the front stereo pair.

First the pair's rectified rows are checked on a few frames, and the right camera's rotation
refined when they are more than ``self_check_max_px`` apart (``depth/selfcheck.py``); the status
records the residual before and after under ``measurements.stereo_self_check`` and warns when it
stays above that or cannot be measured.

Per frame: rectify and match the two front cameras (OpenCV SGBM by default, pluggable), keep
the disparities that pass the left-right check, lift them to 3-D points, z-buffer them into
each view (the RGB camera and the left front camera) and fill the gaps between splatted points
by nearest-neighbour within ``fill_px`` (a distance transform). ``conf`` marks the measured
pixels (passed the left-right check), before filling: filling carries an object's depth a few
pixels onto the background beside it, where the other camera could not see.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from aria2mano.depth.selfcheck import SelfCheckParams, self_check
from aria2mano.depth.stereo import Matcher, RectifiedPair, SGBMMatcher, rectify, stereo_depth
from aria2mano.io.recording import Recording
from aria2mano.pipeline.images import write_depth, write_png
from aria2mano.pipeline.status import Rejected, StageResult, write_json
from aria2mano.pipeline.views import VIEW_LABELS, fill_holes, pinhole_view, pixel_rays, splat_depth


@dataclass(frozen=True)
class DepthParams:
    min_depth_m: float = 0.2  # sets the disparity search range
    max_depth_m: float = 3.0
    fill_px: float = 4.0
    min_confident_fraction: float = 0.05  # below this in every frame: no usable depth
    self_check_frames: int = 6  # frames whose rows the stereo self-check measures (0: no check)
    self_check_max_px: float = 0.3  # residual row offset above which the pair is refined, and
    # the status warns when refining does not bring it under


def run_depth(
    rec: Recording, folder: Path, params: DepthParams, matcher: Matcher | None = None
) -> StageResult:
    if not rec.stereo_pairs:
        raise Rejected("no_stereo_pair", "recording.json lists no stereo pair")
    left, right = (rec.cameras[label] for label in rec.stereo_pairs[0])
    result = StageResult()
    if params.self_check_frames > 0:
        pair = _checked_pair(left, right, params, result)
    else:
        pair = rectify(left.camera, right.camera, min_depth_m=params.min_depth_m)
    matcher = matcher or SGBMMatcher(max_disparity=pair.max_disparity)
    views = [pinhole_view(rec.cameras[label]) for label in VIEW_LABELS if label in rec.cameras]
    rays = pixel_rays(pair.K, pair.width, pair.height)
    R, t = pair.T_device_rect[:3, :3], pair.T_device_rect[:3, 3]
    for view in views:
        result.outputs.append(write_json(folder / view.label / "camera.json", view.to_json(), sort_keys=True))
    best = 0.0
    for k, t_ns in enumerate(left.timestamps_ns):
        # The right frame closest in time (the pair is captured together on Aria).
        j = int(np.argmin(np.abs(right.timestamps_ns - t_ns)))
        depth, ok = stereo_depth(pair, left.image(k), right.image(j), matcher)
        ok &= (depth > params.min_depth_m) & (depth < params.max_depth_m)
        points = (rays[ok] * depth[ok][:, None]) @ R.T + t
        for view in views:
            i = int(np.argmin(np.abs(view.stream.timestamps_ns - t_ns)))
            if abs(int(view.stream.timestamps_ns[i]) - int(t_ns)) > 20_000_000:  # 20 ms
                continue
            measured = splat_depth(points, view)
            d = fill_holes(measured, params.fill_px)
            best = max(best, float((d > 0).mean()))
            stamp = view.stream.timestamps_ns[i]
            result.outputs.append(write_depth(folder / view.label / f"{stamp}.depth.png", d))
            conf = (measured > 0).astype(np.uint8) * 255  # measured here, before the fill
            result.outputs.append(write_png(folder / view.label / f"{stamp}.conf.png", conf))
    if best < params.min_confident_fraction:
        raise Rejected("no_confident_depth", f"at most {best:.1%} of a view has confident depth")
    return result


def _checked_pair(left, right, params: DepthParams, result: StageResult) -> RectifiedPair:
    """The stereo self-check on ``self_check_frames`` frames spread over the recording."""
    count = len(left.timestamps_ns)
    picks = np.unique(np.linspace(0, count - 1, min(count, params.self_check_frames)).round().astype(int))
    frames = []
    for k in picks:
        j = int(np.argmin(np.abs(right.timestamps_ns - left.timestamps_ns[k])))
        frames.append((left.image(int(k)), right.image(j)))
    check_params = SelfCheckParams(threshold_px=params.self_check_max_px)
    pair, check = self_check(left.camera, right.camera, frames, params.min_depth_m, check_params)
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
    return pair


def depth_params_json(params: DepthParams) -> dict:
    return asdict(params)
