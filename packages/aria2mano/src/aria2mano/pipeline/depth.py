"""Stage ``depth``: metric depth and confidence in every pinhole view from the front stereo pair.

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

from aria2mano.depth.stereo import Matcher, SGBMMatcher, rectify, stereo_depth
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


def run_depth(
    rec: Recording, folder: Path, params: DepthParams, matcher: Matcher | None = None
) -> StageResult:
    if not rec.stereo_pairs:
        raise Rejected("no_stereo_pair", "recording.json lists no stereo pair")
    left, right = (rec.cameras[label] for label in rec.stereo_pairs[0])
    pair = rectify(left.camera, right.camera, min_depth_m=params.min_depth_m)
    matcher = matcher or SGBMMatcher(max_disparity=pair.max_disparity)
    views = [pinhole_view(rec.cameras[label]) for label in VIEW_LABELS if label in rec.cameras]
    rays = pixel_rays(pair.K, pair.width, pair.height)
    R, t = pair.T_device_rect[:3, :3], pair.T_device_rect[:3, 3]
    result = StageResult()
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


def depth_params_json(params: DepthParams) -> dict:
    return asdict(params)
