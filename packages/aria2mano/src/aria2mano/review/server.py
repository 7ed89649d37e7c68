"""``aria2mano review WORK``: a local web page to check and correct processed recordings.

The server binds to 127.0.0.1 by default and serves only what it derives from ``WORK``: the
page, a JSON API, and frames rendered from the recordings that ``WORK/<id>/source.json`` names.
Nothing is read from a path the browser sends; recordings are addressed by id and frames by
timestamp, and both are checked against what exists.

API (JSON unless noted):
  GET  /api/recordings                    ids, stage states, review decisions
  GET  /api/rec/<id>                      frames, grasp frame, prompts (view pixels), decision
  GET  /api/rec/<id>/frame/<ts>.jpg       the RGB pinhole view with the object mask overlaid
  POST /api/rec/<id>/prompts              {timestamp_ns, points: [{u, v, positive}]} -> re-propagate
  POST /api/rec/<id>/grasp_frame          {timestamp_ns} -> refit from the grasp-frame stage
  POST /api/rec/<id>/decision             {decision: accept|reject|pending, notes, reviewer}
Edits rerun the affected stages in the server process and leave the review pending; approval
writes the ``review.json`` that ``aria2mano export`` requires.

Other web pages open in the reviewer's browser must not reach the API. Every request must name
the served address in ``Host`` (a DNS-rebinding page names its own), and a POST must also send
``Content-Type: application/json`` (a cross-site form cannot), an ``Origin`` of the served
address when it sends one, and ``X-Review-Token``: a random token made when the server starts
and written into the page it serves. Refusals are JSON errors (400, 403, 411, 413, 415), never a
dropped connection.

Bodies are read by one request layer (``read_body``): ``Content-Length`` a non-negative integer
of at most 1 MiB, the whole body within the handler's time-out, a JSON object with finite numbers
only; each field is then read by its type (``_integer``, ``_number``, ``_text``), so a wrong type
is a 400 naming the field. An edit that changes nothing (the current prompts or grasp frame
posted back, the same decision) leaves the work folder byte-identical and answers
``{"state": "unchanged", "reason": ...}``.
"""

from __future__ import annotations

import json
import math
import re
import secrets
import threading
from dataclasses import replace
from functools import cached_property
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib.resources import files
from pathlib import Path
from urllib.parse import urlsplit

import cv2
import numpy as np

from aria2mano.errors import InputError
from aria2mano.io.atomic import write_json
from aria2mano.io.recording import Recording, read_recording
from aria2mano.pipeline.process import ProcessConfig, process_recording, set_review
from aria2mano.pipeline.status import STAGES, read_status
from aria2mano.pipeline.views import PinholeView, pinhole_view

MAX_BODY_BYTES = 1 << 20


class BadRequest(Exception):
    """A request the layer refuses before any field is read: answered with ``status``."""

    def __init__(self, status: HTTPStatus, message: str) -> None:
        super().__init__(message)
        self.status = status


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"number {text} is out of range")
    return value


def _constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


def read_body(headers, rfile) -> dict:
    """The JSON object a POST carries, read by its ``Content-Length``; ``BadRequest`` otherwise."""
    declared = headers.get("Content-Length")
    if declared is None:
        raise BadRequest(HTTPStatus.LENGTH_REQUIRED, "Content-Length: required")
    if not declared.strip().isdigit():
        raise BadRequest(
            HTTPStatus.BAD_REQUEST, f"Content-Length: expected a non-negative integer, got {declared!r}"
        )
    length = int(declared)
    if length > MAX_BODY_BYTES:
        raise BadRequest(
            HTTPStatus.REQUEST_ENTITY_TOO_LARGE, f"body of {length} bytes, at most {MAX_BODY_BYTES}"
        )
    data = rfile.read(length)
    if len(data) != length:
        raise BadRequest(HTTPStatus.BAD_REQUEST, f"body of {len(data)} bytes, Content-Length said {length}")
    try:
        body = json.loads(data or b"{}", parse_float=_finite, parse_constant=_constant)
    except (ValueError, RecursionError) as exc:
        raise BadRequest(HTTPStatus.BAD_REQUEST, f"body: expected JSON ({exc})") from None
    if not isinstance(body, dict):
        raise BadRequest(HTTPStatus.BAD_REQUEST, f"body: expected a JSON object, got {type(body).__name__}")
    return body


def _integer(doc: dict, name: str) -> int:
    value = doc.get(name)
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"{name}: expected an integer, got {value!r}")
    return value


def _number(doc: dict, name: str) -> float:
    value = doc.get(name)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{name}: expected a number, got {value!r}")
    return float(value)


def _text(doc: dict, name: str, default: str | None) -> str | None:
    value = doc.get(name, default)
    if value is not None and not isinstance(value, str):
        raise InputError(f"{name}: expected a string, got {value!r}")
    return value


_ROUTE = re.compile(r"^/api/rec/([A-Za-z0-9_-]+)(?:/(prompts|grasp_frame|decision|frame/(\d+)\.jpg))?$")


class ReviewApp:
    """The state behind the page: one WORK folder and the settings to rerun stages with."""

    def __init__(self, work: Path, cfg: ProcessConfig) -> None:
        self.work = work
        self.cfg = cfg
        self._lock = threading.Lock()  # one rerun at a time
        self._views: dict[str, tuple[Recording, PinholeView]] = {}

    def ids(self) -> list[str]:
        return sorted(p.parent.name for p in self.work.glob("*/source.json"))

    def _recording(self, rec_id: str) -> tuple[Recording, PinholeView]:
        if rec_id not in self.ids():
            raise KeyError(rec_id)
        if rec_id not in self._views:
            source = json.loads((self.work / rec_id / "source.json").read_text())["recording"]
            rec = read_recording(source, check_tracks=False)
            self._views[rec_id] = (rec, pinhole_view(rec.rgb))
        return self._views[rec_id]

    def summary(self) -> list[dict]:
        out = []
        for rec_id in self.ids():
            states = {s: (read_status(self.work / rec_id / s) or {}).get("state", "not run") for s in STAGES}
            out.append({"id": rec_id, "stages": states, "decision": self._decision(rec_id)})
        return out

    def _decision(self, rec_id: str) -> str:
        path = self.work / rec_id / "review" / "review.json"
        return json.loads(path.read_text())["decision"] if path.exists() else "pending"

    def detail(self, rec_id: str) -> dict:
        rec, view = self._recording(rec_id)
        work = self.work / rec_id
        grasp = work / "grasp_frame" / "grasp_frame.json"
        prompts = work / "prompts" / "prompts.json"
        points = json.loads(prompts.read_text())["points"] if prompts.exists() else []
        for p in points:  # raw pixels -> the pinhole view the page shows
            ray = rec.cameras[p["camera"]].camera.unproject(np.array([p["u"], p["v"]], float))
            uv = ray[:2] / ray[2] * np.diag(view.K)[:2] + view.K[:2, 2]
            p["u"], p["v"] = float(uv[0]), float(uv[1])
        statuses = {s: read_status(work / s) or {} for s in STAGES}
        problems = {
            s: st.get("reason") or st.get("error")
            for s, st in statuses.items()
            if st.get("state") not in ("done", None)
        }
        return {
            "id": rec_id,
            "frames": [int(t) for t in view.stream.timestamps_ns],
            "width": view.width,
            "height": view.height,
            "points": points,
            "decision": self._decision(rec_id),
            "grasp_frame": json.loads(grasp.read_text())["timestamp_ns"] if grasp.exists() else None,
            "problems": problems,
        }

    def frame_jpeg(self, rec_id: str, t_ns: int) -> bytes:
        _, view = self._recording(rec_id)
        index = np.flatnonzero(view.stream.timestamps_ns == t_ns)
        if not len(index):
            raise KeyError(t_ns)
        image = view.image(int(index[0]))
        mask_path = self.work / rec_id / "masks" / view.label / f"{t_ns}.mask.png"
        mask = cv2.imread(str(mask_path), cv2.IMREAD_GRAYSCALE) if mask_path.exists() else None
        if mask is not None and mask.any():
            image[mask > 0] = (0.55 * image[mask > 0] + [0, 110, 0]).astype(np.uint8)
            contours, _ = cv2.findContours(
                (mask > 0).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE
            )
            cv2.drawContours(image, contours, -1, (60, 255, 60), 1)
        return cv2.imencode(".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 90])[
            1
        ].tobytes()

    def _frame(self, view: PinholeView, body: dict) -> int:
        t_ns = _integer(body, "timestamp_ns")
        if t_ns not in set(view.stream.timestamps_ns.tolist()):
            raise InputError(f"timestamp_ns: no frame at {t_ns}")
        return t_ns

    def set_prompts(self, rec_id: str, body: dict) -> dict:
        rec, view = self._recording(rec_id)
        t_ns = self._frame(view, body)
        points = body.get("points")
        if not isinstance(points, list) or not points:
            raise InputError(f"points: expected a non-empty list of {{u, v, positive}}, got {points!r}")
        raw = []
        for k, p in enumerate(points):  # view pixels -> raw pixels of the recorded frame
            if not isinstance(p, dict):
                raise InputError(f"points[{k}]: expected an object {{u, v, positive}}, got {p!r}")
            u, v = _number(p, "u"), _number(p, "v")
            if not (0 <= u < view.width and 0 <= v < view.height):
                raise InputError(f"points[{k}]: ({u}, {v}) is outside the {view.width} x {view.height} view")
            positive = p.get("positive", True)
            if not isinstance(positive, bool):
                raise InputError(f"points[{k}].positive: expected true or false, got {positive!r}")
            ray = np.linalg.inv(view.K) @ np.array([u, v, 1.0])
            uv, _ = rec.rgb.camera.project(ray)
            raw.append(
                {
                    "camera": rec.rgb.label,
                    "timestamp_ns": t_ns,
                    "u": float(uv[0]),
                    "v": float(uv[1]),
                    "positive": positive,
                }
            )
        if not any(p["positive"] for p in raw):
            raise InputError("points: expected at least one positive point on the object")
        stage = self.work / rec_id / "prompts" / "prompts.json"
        current = json.loads(stage.read_text()) if stage.exists() else {}
        if _same_points(current.get("points", []), raw):
            return _unchanged("the points are those the recording has")
        doc = {
            "format": "hug.stage_status",
            "version": 1,
            "part": "prompts",
            "object_id": current.get("object_id"),  # which object the recording holds stays known
            "points": raw,
        }
        write_json(self.work / rec_id / "review" / "review_prompts.json", doc, sort_keys=True)
        return self._rerun(rec_id, "prompts")

    def set_grasp_frame(self, rec_id: str, body: dict) -> dict:
        _, view = self._recording(rec_id)
        t_ns = self._frame(view, body)
        grasp = self.work / rec_id / "grasp_frame" / "grasp_frame.json"
        if grasp.exists() and json.loads(grasp.read_text()).get("timestamp_ns") == t_ns:
            return _unchanged("the recording already has this grasp frame")
        write_json(
            self.work / rec_id / "review" / "grasp_frame_choice.json", {"timestamp_ns": t_ns}, sort_keys=True
        )
        return self._rerun(rec_id, "grasp_frame")

    def set_decision(self, rec_id: str, body: dict) -> dict:
        self._recording(rec_id)
        decision = _text(body, "decision", None)
        set_review(self.work / rec_id, decision, _text(body, "reviewer", None), _text(body, "notes", ""))
        return {"decision": decision}

    def _rerun(self, rec_id: str, stage: str) -> dict:
        source = json.loads((self.work / rec_id / "source.json").read_text())["recording"]
        with self._lock:
            result = process_recording(Path(source), replace(self.cfg, force=stage))
        edited = self.work / rec_id / "review" / "review.json"
        if edited.exists():  # remember what the review changed
            doc = json.loads(edited.read_text())
            doc["edited"] = sorted(set(doc.get("edited", [])) | {stage})
            write_json(edited, doc, sort_keys=True)
        return result


def _unchanged(reason: str) -> dict:
    """The answer to an edit that posts back what the recording has: nothing rerun or written."""
    return {"state": "unchanged", "reason": reason}


def _same_points(a: list[dict], b: list[dict], tolerance_px: float = 1e-6) -> bool:
    """Whether two prompt lists hold the same points (camera, frame, sign; pixels to the tolerance
    of a round trip through the page's view)."""
    return len(a) == len(b) and all(
        p["camera"] == q["camera"]
        and p["timestamp_ns"] == q["timestamp_ns"]
        and p["positive"] == q["positive"]
        and abs(p["u"] - q["u"]) <= tolerance_px
        and abs(p["v"] - q["v"]) <= tolerance_px
        for p, q in zip(a, b, strict=True)
    )


class _Handler(BaseHTTPRequestHandler):
    timeout: float  # seconds a client has to send its request (socketserver.StreamRequestHandler)
    app: ReviewApp
    token: str  # written into the page; required on every POST
    hosts: frozenset[str]  # accepted Host headers: the served address and its loopback names

    def log_message(self, *args) -> None:  # quiet; the CLI prints the address
        pass

    def _send(self, status: int, body: bytes, kind: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, doc: object) -> None:
        self._send(status, json.dumps(doc).encode(), "application/json")

    @cached_property
    def _page(self) -> bytes:
        page = files("aria2mano.review").joinpath("page.html").read_text()
        return page.replace("__REVIEW_TOKEN__", self.token).encode()

    def _refused(self, post: bool) -> bool:
        """Answer and return True when the request does not come from the served page."""
        if self.headers.get("Host", "") not in self.hosts:
            self._json(HTTPStatus.FORBIDDEN, {"error": "unexpected Host header"})
            return True
        if not post:
            return False
        origin = self.headers.get("Origin")
        if origin is not None and urlsplit(origin).netloc not in self.hosts:
            self._json(HTTPStatus.FORBIDDEN, {"error": "cross-origin request refused"})
            return True
        if self.headers.get("Content-Type", "").split(";")[0].strip() != "application/json":
            self._json(
                HTTPStatus.UNSUPPORTED_MEDIA_TYPE, {"error": "expected Content-Type: application/json"}
            )
            return True
        if not secrets.compare_digest(self.headers.get("X-Review-Token", ""), self.token):
            self._json(HTTPStatus.FORBIDDEN, {"error": "missing or wrong X-Review-Token"})
            return True
        return False

    def do_GET(self) -> None:
        if self._refused(post=False):
            return
        path = urlsplit(self.path).path  # the page adds a query to frame URLs against caching
        try:
            if path in ("/", "/index.html"):
                return self._send(HTTPStatus.OK, self._page, "text/html; charset=utf-8")
            if path == "/api/recordings":
                return self._json(HTTPStatus.OK, self.app.summary())
            m = _ROUTE.match(path)
            if m and m.group(2) is None:
                return self._json(HTTPStatus.OK, self.app.detail(m.group(1)))
            if m and m.group(3):
                return self._send(
                    HTTPStatus.OK, self.app.frame_jpeg(m.group(1), int(m.group(3))), "image/jpeg"
                )
        except KeyError:
            pass
        self._json(HTTPStatus.NOT_FOUND, {"error": "not found"})

    def do_POST(self) -> None:
        if self._refused(post=True):
            return
        m = _ROUTE.match(urlsplit(self.path).path)
        if not m or m.group(2) not in ("prompts", "grasp_frame", "decision"):
            return self._json(HTTPStatus.NOT_FOUND, {"error": "not found"})
        try:
            body = read_body(self.headers, self.rfile)
            action = {
                "prompts": self.app.set_prompts,
                "grasp_frame": self.app.set_grasp_frame,
                "decision": self.app.set_decision,
            }[m.group(2)]
            self._json(HTTPStatus.OK, action(m.group(1), body))
        except BadRequest as exc:
            self._json(exc.status, {"error": str(exc)})
        except TimeoutError:
            self._json(HTTPStatus.REQUEST_TIMEOUT, {"error": f"body not received within {self.timeout} s"})
        except KeyError:
            self._json(HTTPStatus.NOT_FOUND, {"error": "no such recording or frame"})
        except InputError as exc:
            self._json(HTTPStatus.BAD_REQUEST, {"error": str(exc)})
        except Exception as exc:  # a bug: answered, never a dropped connection
            self._json(
                HTTPStatus.INTERNAL_SERVER_ERROR, {"error": f"internal error ({type(exc).__name__}: {exc})"}
            )


def make_server(
    app: ReviewApp, host: str = "127.0.0.1", port: int = 8765, *, timeout_s: float = 10.0
) -> ThreadingHTTPServer:
    """The server on ``host:port`` (port 0: any free one); a port in use is an ``InputError``.
    ``timeout_s``: how long a client may take to send a request before it is answered 408."""
    handler = type(
        "Handler",
        (_Handler,),
        {"app": app, "token": secrets.token_urlsafe(24), "hosts": frozenset(), "timeout": timeout_s},
    )
    try:
        server = ThreadingHTTPServer((host, port), handler)
    except OSError as exc:
        raise InputError(
            f"port {port}: cannot serve on {host} ({exc.strerror or exc})", param="port"
        ) from None
    bound = server.server_address[1]
    names = {host, "127.0.0.1", "localhost"} if host in ("127.0.0.1", "localhost") else {host}
    handler.hosts = frozenset(f"{name}:{bound}" for name in names)
    return server
