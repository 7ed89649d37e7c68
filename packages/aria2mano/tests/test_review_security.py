"""The review server refuses what does not come from its own page: a foreign Host (DNS
rebinding), a cross-origin POST, a non-JSON body (a cross-site form), a POST without the page's
token; malformed bodies are JSON errors, and a port in use is a one-line error."""

from __future__ import annotations

import http.client
import json
import re
import threading
from pathlib import Path

import pytest

from aria2mano.errors import InputError
from aria2mano.pipeline.process import ProcessConfig
from aria2mano.review.server import ReviewApp, make_server


@pytest.fixture()
def served(tmp_path: Path):
    work = tmp_path / "work"
    work.mkdir()
    server = make_server(ReviewApp(work, ProcessConfig(work=work)), "127.0.0.1", 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield server.server_address[1]
    server.shutdown()
    server.server_close()


def request(
    port: int, method: str, path: str, body: bytes | None = None, **headers: str
) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.putrequest(method, path, skip_host=True)
    for name, value in {"Host": f"127.0.0.1:{port}", **headers}.items():
        conn.putheader(name.replace("_", "-"), value)
    conn.putheader("Content-Length", str(len(body or b"")))
    conn.endheaders(body)
    response = conn.getresponse()
    return response.status, response.read()


def test_only_the_served_page_may_change_state(served: int) -> None:
    port = served
    status, page = request(port, "GET", "/")
    token = re.search(rb'const TOKEN = "([^"]+)"', page)[1].decode()
    assert status == 200 and len(token) >= 24
    assert request(port, "GET", "/api/recordings")[0] == 200
    assert request(port, "GET", "/api/recordings", Host=f"localhost:{port}")[0] == 200
    assert request(port, "GET", "/api/recordings", Host="attacker.example:80")[0] == 403  # rebinding
    decision = json.dumps({"decision": "accept"}).encode()
    url = "/api/rec/missing/decision"
    json_type = {"Content_Type": "application/json"}
    assert request(port, "POST", url, decision, **json_type)[0] == 403  # no token
    assert request(port, "POST", url, decision, **json_type, X_Review_Token="wrong")[0] == 403
    good = {**json_type, "X_Review_Token": token}
    assert request(port, "POST", url, decision, **good, Origin="http://attacker.example")[0] == 403
    assert request(port, "POST", url, decision, Content_Type="text/plain", X_Review_Token=token)[0] == 415
    for body in (b"[]", b"null", b"{not json"):
        status, reply = request(port, "POST", url, body, **good)
        assert status == 400 and "error" in json.loads(reply)
    assert (
        request(port, "POST", url, decision, **good, Origin=f"http://127.0.0.1:{port}")[0] == 404
    )  # allowed


def test_a_port_in_use_is_a_clean_error(served: int, tmp_path: Path) -> None:
    with pytest.raises(InputError, match=f"--port {served}: cannot serve"):
        make_server(ReviewApp(tmp_path, ProcessConfig(work=tmp_path)), "127.0.0.1", served)
