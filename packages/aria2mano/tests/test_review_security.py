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
    server = make_server(ReviewApp(work, ProcessConfig(work=work)), "127.0.0.1", 0, timeout_s=1.0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield server.server_address[1]
    server.shutdown()
    server.server_close()


def request(
    port: int, method: str, path: str, body: bytes | None = None, length: str | None = "auto", **headers: str
) -> tuple[int, bytes]:
    """One request; ``length`` is the Content-Length header sent ("auto": the body's, None: none)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.putrequest(method, path, skip_host=True)
    for name, value in {"Host": f"127.0.0.1:{port}", **headers}.items():
        conn.putheader(name.replace("_", "-"), value)
    if length is not None:
        conn.putheader("Content-Length", str(len(body or b"")) if length == "auto" else length)
    conn.endheaders(body)
    response = conn.getresponse()
    return response.status, response.read()


def test_only_the_served_page_may_change_state(served: int) -> None:
    port = served
    status, page = request(port, "GET", "/")
    token = re.search(rb'const TOKEN = "([^"]+)"', page)[1].decode()
    assert status == 200
    assert len(token) >= 24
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
        assert status == 400
        assert "error" in json.loads(reply)
    assert (
        request(port, "POST", url, decision, **good, Origin=f"http://127.0.0.1:{port}")[0] == 404
    )  # allowed


def _token(port: int) -> str:
    return re.search(rb'const TOKEN = "([^"]+)"', request(port, "GET", "/")[1])[1].decode()


def test_the_request_layer_refuses_malformed_bodies_with_a_json_error(served: int) -> None:
    """Every refusal is an answer (never a hang or a dropped connection) and names what is wrong."""
    port = served
    good = {"Content_Type": "application/json", "X_Review_Token": _token(port)}
    url = "/api/rec/missing/decision"
    cases = [  # (body, Content-Length, status, what the error names)
        (b"{}", "-1", 400, "Content-Length"),
        (b"{}", "1e3", 400, "Content-Length"),
        (b"{}", None, 411, "Content-Length"),
        (b"{}", str(2 << 20), 413, "at most"),
        (b'{"timestamp_ns": 1e400}', "auto", 400, "out of range"),
        (b'{"u": NaN}', "auto", 400, "NaN"),
        (b'{"u": -Infinity}', "auto", 400, "Infinity"),
        (b"[" * 100_000 + b"]" * 100_000, "auto", 400, "JSON"),
    ]
    for body, length, status, names in cases:
        got, reply = request(port, "POST", url, body, length=length, **good)
        assert (got, names in json.loads(reply)["error"]) == (status, True), (body[:40], length, reply)
    # A body shorter than its Content-Length: answered after the time-out, not held open.
    got, reply = request(port, "POST", url, b"{}", length="50", **good)
    assert got == 408
    assert "within" in json.loads(reply)["error"]


def test_fields_are_read_by_their_type(tmp_path: Path) -> None:
    """Wrong types are InputErrors naming the field, before anything is looked up or written."""
    from aria2mano.review.server import _integer, _number, _text

    assert _integer({"timestamp_ns": 12}, "timestamp_ns") == 12
    for doc in ({"timestamp_ns": "12"}, {"timestamp_ns": 1.5}, {"timestamp_ns": True}, {}):
        with pytest.raises(InputError, match="timestamp_ns: expected an integer"):
            _integer(doc, "timestamp_ns")
    assert _number({"u": 3}, "u") == 3.0
    with pytest.raises(InputError, match="u: expected a number"):
        _number({"u": "3"}, "u")
    assert _text({}, "notes", "") == ""
    assert _text({"reviewer": None}, "reviewer", None) is None
    with pytest.raises(InputError, match="reviewer: expected a string"):
        _text({"reviewer": ["x"]}, "reviewer", None)


def test_a_port_in_use_is_a_clean_error(served: int, tmp_path: Path) -> None:
    with pytest.raises(InputError, match=f"^port {served}: cannot serve"):
        make_server(ReviewApp(tmp_path, ProcessConfig(work=tmp_path)), "127.0.0.1", served)
