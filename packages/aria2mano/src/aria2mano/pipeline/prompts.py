"""Stage ``prompts``: the object's point prompts, from a file (or the review app).

A locator (for instance a vision-language model behind HTTP) can stand in for a person: any
object with ``locate(recording) -> list[Prompt]`` plugs in. None ships enabled; the default is
the prompts file, whose schema is docs/formats.md §5 ``prompts.json``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Protocol

from aria2mano.errors import InputError
from aria2mano.io.atomic import write_json
from aria2mano.io.recording import Recording
from aria2mano.pipeline.status import Rejected, StageResult


@dataclass(frozen=True)
class Prompt:
    """A point on (``positive``) or off the object, raw image pixels of one frame."""

    camera: str
    timestamp_ns: int
    u: float
    v: float
    positive: bool = True


class Locator(Protocol):
    def locate(self, recording: Recording) -> list[Prompt]: ...


@dataclass(frozen=True)
class HttpLocator:
    """Asks a pointing service (e.g. a vision-language model behind HTTP) where the object is.

    POSTs ``{"recording", "camera", "timestamp_ns", "image_jpeg_base64", "prompt"}`` for one RGB
    frame without a tracked hand and expects ``{"points": [{"u", "v", "positive"}]}`` in that
    frame's raw pixels. Off unless ``aria2mano process --locator-url`` is given."""

    url: str
    prompt: str = "the object the hand is about to grasp"
    timeout_s: float = 60.0

    def locate(self, recording: Recording) -> list[Prompt]:
        import base64
        import urllib.error
        import urllib.request

        import cv2
        import numpy as np

        stream = recording.rgb
        # The first frame two seconds in with no hand tracked near it: the object alone.
        if recording.hand_tracking_file is None:
            hand_times = np.zeros(0, np.int64)
        else:
            tracked = recording.hand_tracking()
            hand_times = tracked.t_ns[(tracked.confidence > 0).any(1)]
        start = stream.timestamps_ns[0]
        alone = [
            k
            for k, t in enumerate(stream.timestamps_ns)
            if t - start >= 2e9 and not (np.abs(hand_times - t) < 5e7).any()
        ]
        index = alone[0] if alone else 0
        t_ns = int(stream.timestamps_ns[index])
        jpeg = cv2.imencode(".jpg", cv2.cvtColor(stream.image(index), cv2.COLOR_RGB2BGR))[1].tobytes()
        body = json.dumps(
            {
                "recording": recording.id,
                "camera": stream.label,
                "timestamp_ns": t_ns,
                "image_jpeg_base64": base64.b64encode(jpeg).decode(),
                "prompt": self.prompt,
            }
        ).encode()
        request = urllib.request.Request(self.url, body, {"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                doc = json.loads(response.read())
            return [
                Prompt(stream.label, t_ns, float(p["u"]), float(p["v"]), bool(p.get("positive", True)))
                for p in doc["points"]
            ]
        except (
            urllib.error.URLError,
            TimeoutError,
            json.JSONDecodeError,
            KeyError,
            TypeError,
            ValueError,
        ) as exc:
            raise InputError(f"{self.url}: the locator gave no usable points ({exc})") from None


def read_prompts(path: Path, rec: Recording) -> tuple[list[Prompt], str | None]:
    """Points of a prompts file, checked against the recording's cameras and frames."""
    try:
        doc = json.loads(Path(path).read_text())
        points = [
            Prompt(
                str(p["camera"]),
                int(p["timestamp_ns"]),
                float(p["u"]),
                float(p["v"]),
                bool(p.get("positive", True)),
            )
            for p in doc["points"]
        ]
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise InputError(
            f"{path}: expected a prompts file with points [camera, timestamp_ns, u, v] ({exc})"
        ) from None
    for k, p in enumerate(points):
        stream = rec.cameras.get(p.camera)
        if stream is None:
            raise InputError(f"{path}: points[{k}].camera: {p.camera!r} is not a camera of {rec.id}")
        if p.timestamp_ns not in set(stream.timestamps_ns.tolist()):
            raise InputError(f"{path}: points[{k}].timestamp_ns: no {p.camera} frame at {p.timestamp_ns}")
        if not (0 <= p.u < stream.camera.width and 0 <= p.v < stream.camera.height):
            raise InputError(f"{path}: points[{k}]: ({p.u}, {p.v}) is outside the image")
    return points, doc.get("object_id")


def run_prompts(
    rec: Recording, folder: Path, source: Path | None, locator: Locator | None = None
) -> StageResult:
    if source is not None:
        points, object_id = read_prompts(source, rec)
        kind = "review" if source.name == "review_prompts.json" else "file"
    elif locator is not None:
        points, object_id, kind = locator.locate(rec), None, "locator"
    else:
        raise Rejected("no_prompts", "no prompts file given (prompts) and no locator")
    if not any(p.positive for p in points):
        raise Rejected("no_prompts", "the prompts hold no positive point")
    doc = {
        "format": "hug.stage_status",
        "version": 1,
        "part": "prompts",
        "source": kind,
        "object_id": object_id,
        "points": [asdict(p) for p in points],
    }
    return StageResult([write_json(folder / "prompts.json", doc, sort_keys=True)])


def load_stage_prompts(folder: Path) -> list[Prompt]:
    doc = json.loads((folder / "prompts.json").read_text())
    return [Prompt(**p) for p in doc["points"]]
