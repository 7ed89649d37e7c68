"""The review app's edits change only what they edit (no browser: the page's own requests).

An edit that posts back what the recording has (its prompt points, its grasp frame, its decision)
leaves the work folder byte-identical; a real prompt edit keeps the recording's ``object_id``, so
its grasps can still be scored. Slow: processes one recording of the shared synthetic world.
"""

from __future__ import annotations

import http.client
import json
import re
import threading
from pathlib import Path

import pytest

from aria2mano.pipeline.process import ProcessConfig
from aria2mano.review.server import ReviewApp, make_server

pytestmark = pytest.mark.slow


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def served(world: Path, cli, tmp_path_factory: pytest.TempPathFactory):
    work = tmp_path_factory.mktemp("edits") / "work"
    rec = sorted((world / "recordings").iterdir())[0]
    cli("aria2mano", "process", str(rec), "--work", str(work), "--prompts", str(world / "prompts"))
    server = make_server(ReviewApp(work, ProcessConfig(work=work, prompts=world / "prompts")), "127.0.0.1", 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    port = server.server_address[1]

    def call(method: str, path: str, doc: dict | None = None) -> tuple[int, dict]:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=300)
        headers = {"Host": f"127.0.0.1:{port}", "Content-Type": "application/json", "X-Review-Token": token}
        conn.request(method, path, json.dumps(doc).encode() if doc is not None else None, headers)
        response = conn.getresponse()
        body = response.read()
        return response.status, (json.loads(body) if "json" in response.getheader("Content-Type") else {})

    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.request("GET", "/", headers={"Host": f"127.0.0.1:{port}"})
    token = re.search(rb'const TOKEN = "([^"]+)"', conn.getresponse().read())[1].decode()
    yield call, work, rec.name
    server.shutdown()


def test_edits_that_change_nothing_write_nothing(served) -> None:
    call, work, rec_id = served
    before = _snapshot(work)
    status, detail = call("GET", f"/api/rec/{rec_id}")
    assert status == 200
    assert detail["points"]
    assert detail["grasp_frame"] is not None
    frame = detail["points"][0]["timestamp_ns"]
    points = [{"u": p["u"], "v": p["v"], "positive": p["positive"]} for p in detail["points"]]
    for path, doc in (
        ("prompts", {"timestamp_ns": frame, "points": points}),
        ("grasp_frame", {"timestamp_ns": detail["grasp_frame"]}),
        ("prompts", {"timestamp_ns": frame, "points": points}),  # and again, after another edit
    ):
        status, reply = call("POST", f"/api/rec/{rec_id}/{path}", doc)
        assert status == 200, reply
        assert reply["state"] == "unchanged", reply
    assert _snapshot(work) == before


def test_a_prompt_edit_keeps_the_object_id(served) -> None:
    call, work, rec_id = served
    object_id = json.loads((work / rec_id / "prompts" / "prompts.json").read_text())["object_id"]
    assert object_id is not None  # the world's prompts name the object
    status, detail = call("GET", f"/api/rec/{rec_id}")
    frame = detail["points"][0]["timestamp_ns"]
    moved = [{"u": p["u"] + 1.0, "v": p["v"], "positive": p["positive"]} for p in detail["points"]]
    status, reply = call("POST", f"/api/rec/{rec_id}/prompts", {"timestamp_ns": frame, "points": moved})
    assert status == 200, reply
    prompts = json.loads((work / rec_id / "prompts" / "prompts.json").read_text())
    assert prompts["source"] == "review"
    assert prompts["object_id"] == object_id
    for bad, names in (
        ({"timestamp_ns": frame, "points": [{"u": -5.0, "v": 3.0}]}, "outside"),
        ({"timestamp_ns": frame, "points": [{"u": 5.0, "v": 3.0, "positive": "yes"}]}, "positive"),
        ({"timestamp_ns": str(frame), "points": moved}, "timestamp_ns: expected an integer"),
        ({"timestamp_ns": frame, "points": []}, "points: expected a non-empty list"),
    ):
        before = _snapshot(work)
        status, reply = call("POST", f"/api/rec/{rec_id}/prompts", bad)
        assert (status, names in reply["error"]) == (400, True), reply
        assert _snapshot(work) == before
    status, reply = call("POST", f"/api/rec/{rec_id}/decision", {"decision": "accept", "reviewer": ["x"]})
    assert status == 400
    assert "reviewer: expected a string" in reply["error"]
