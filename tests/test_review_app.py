"""The review app in a real browser (Debian's Chromium driven by playwright): open a processed
synthetic recording, put a point on the object, re-propagate, approve; the export then holds it.

Skips when playwright or a Chromium binary is missing. Slow: shares the synthetic world.
"""

from __future__ import annotations

import json
import shutil
import threading
from pathlib import Path

import cv2
import numpy as np
import pytest

from aria2mano.io.recording import read_recording
from aria2mano.pipeline.process import ProcessConfig
from aria2mano.pipeline.views import pinhole_view
from aria2mano.review.server import ReviewApp, make_server

pytestmark = pytest.mark.slow
CHROMIUM = next((p for p in ("/usr/bin/chromium", "/usr/bin/chromium-browser") if Path(p).exists()), None)


@pytest.fixture(scope="module")
def reviewed(world: Path, cli, tmp_path_factory: pytest.TempPathFactory):
    sync_api = pytest.importorskip("playwright.sync_api")
    if CHROMIUM is None:
        pytest.skip("no Chromium binary (Debian package chromium)")
    work = tmp_path_factory.mktemp("review") / "work"
    rec = sorted((world / "recordings").iterdir())[0]
    cli("aria2mano", "process", str(rec), "--work", str(work), "--prompts", str(world / "prompts"))
    server = make_server(ReviewApp(work, ProcessConfig(work=work, prompts=world / "prompts")), "127.0.0.1", 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield sync_api, work, rec, f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()


def test_click_through_one_recording(reviewed, world: Path, cli, tmp_path: Path) -> None:
    sync_api, work, rec_dir, url = reviewed
    rec_id = rec_dir.name
    prompt = json.loads((world / "prompts" / f"{rec_id}.json").read_text())["points"][0]
    rec = read_recording(rec_dir)
    view = pinhole_view(rec.rgb)
    ray = rec.rgb.camera.unproject(np.array([prompt["u"], prompt["v"]], float))
    u, v = ray[:2] / ray[2] * np.diag(view.K)[:2] + view.K[:2, 2]  # the object, in the page's view
    (work / rec_id / "review" / "review.json").unlink()
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(url)
        page.click(f"button[data-id='{rec_id}']")
        page.wait_for_function("document.getElementById('frame').naturalWidth > 0")
        assert page.evaluate("document.getElementById('frame').naturalWidth") == view.width
        frame = view.stream.timestamps_ns.tolist().index(prompt["timestamp_ns"])
        page.fill("#slider", str(frame))
        page.dispatch_event("#slider", "input")
        page.wait_for_function("document.getElementById('frame').complete")
        page.click("#clear")  # replace the file's prompt with the one clicked here
        box = page.locator("#frame").bounding_box()
        scale = box["width"] / view.width
        # Two view pixels off the file's point, so that the post is an edit and not the same point.
        page.mouse.click(box["x"] + (u + 2.0) * scale, box["y"] + v * scale)
        page.click("#propagate")
        done = "document.getElementById('status').textContent.startsWith('re-propagate: ')"
        page.wait_for_function(done, timeout=120_000)
        assert page.text_content("#status").startswith("re-propagate: done"), page.text_content("#status")
        page.click("#accept")
        page.wait_for_function("document.getElementById('decision').textContent === 'review: accept'")
        page.screenshot(path=str(tmp_path / "review.png"))
        browser.close()
    review = json.loads((work / rec_id / "review" / "review.json").read_text())
    assert review["decision"] == "accept"
    prompts = json.loads((work / rec_id / "prompts" / "prompts.json").read_text())
    assert prompts["source"] == "review"
    assert len(prompts["points"]) == 1
    # The clicked point is on the object in the recorded (raw) frame.
    stamp = prompt["timestamp_ns"]
    labels = cv2.imread(
        str(world / "_gt" / rec_id / "labels" / "camera-rgb" / f"{stamp}.png"), cv2.IMREAD_UNCHANGED
    )
    clicked = prompts["points"][0]
    assert labels[round(clicked["v"]), round(clicked["u"])] == 1
    dataset = tmp_path / "dataset"
    cli("aria2mano", "export", str(work), "-o", str(dataset))
    doc = json.loads((dataset / "dataset.json").read_text())
    assert [r["id"] for r in doc["recordings"]] == [rec_id]
    assert doc["counts"]["entries"] > 0


def test_serves_only_the_work_folder(reviewed) -> None:
    import urllib.error
    import urllib.request

    _, _, rec_dir, url = reviewed
    for path in (
        "api/rec/..%2F..%2Fetc/frame/1.jpg",
        "../../etc/passwd",
        "api/rec/nope",
        f"api/rec/{rec_dir.name}/frame/123.jpg",
    ):
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(url + path)
        assert err.value.code == 404
    with urllib.request.urlopen(url + "api/recordings") as r:
        assert [d["id"] for d in json.loads(r.read())] == [rec_dir.name]
    assert shutil.which("aria2mano")  # the CLI that serves this is installed
