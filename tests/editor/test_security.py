"""The editor's security rules against a real server: the token on HTTP and
WebSocket, the Host check (DNS rebinding), the Origin check, path traversal,
bounded uploads and the Content-Security-Policy."""

from __future__ import annotations

import json
import re

import httpx
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from skeletal.editor.guard import MAX_UPLOAD
from tests.editor.conftest import read_doc

DOC = {"skeletal": 1, "canvas": {"width": 200, "height": 100}, "strokes": {},
       "items": [{"type": "polygon", "points": [[10, 10], [50, 10], [30, 40]]}]}


@pytest.fixture(scope="module")
def server(start_server, tmp_path_factory):
    folder = tmp_path_factory.mktemp("secure")
    doc = folder / "doc.json"
    doc.write_text(json.dumps(DOC))
    (folder.parent / "outside.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'/>")
    return start_server(doc)


def get(server, path, token=True, host=None, **kw):
    path, _, query = path.partition("?")
    params = dict(p.split("=", 1) for p in query.split("&") if p)
    if token:
        params["token"] = server.token
    headers = {"host": host} if host else {}
    return httpx.get(server.origin + path, params=params, headers=headers, **kw)


def test_first_line_is_the_url_with_token(server):
    assert server.url == f"http://127.0.0.1:{server.port}/?token={server.token}"
    assert len(server.token) >= 32


@pytest.mark.parametrize("path", ["/", "/static/main.js", "/export?format=svg",
                                  "/thumbnail?stroke=library:rope"])
def test_http_needs_the_token(server, path):
    assert get(server, path, token=False).status_code == 403
    sep = "&" if "?" in path else "?"
    assert httpx.get(server.origin + path + sep + "token=" + "x" * 32).status_code == 403
    assert get(server, path).status_code == 200


def test_cookie_from_the_page_carries_the_token(server):
    with httpx.Client() as client:
        assert client.get(server.url).status_code == 200
        assert client.get(server.origin + "/static/main.js").status_code == 200


@pytest.mark.parametrize("host", ["evil.example:80", "evil.example", "127.0.0.1:1",
                                  "localhost", "127.0.0.1.nip.io"])
def test_foreign_host_is_refused(server, host):
    assert get(server, "/", host=host).status_code in (403, 421)


def test_localhost_host_is_accepted(server):
    assert get(server, "/", host=f"localhost:{server.port}").status_code == 200


def ws_url(server, token=True):
    return f"ws://127.0.0.1:{server.port}/ws" + (f"?token={server.token}" if token else "")


def test_websocket_needs_the_token(server):
    with pytest.raises(InvalidStatus) as e:
        connect(ws_url(server, token=False)).close()
    assert e.value.response.status_code == 403


def test_websocket_refuses_foreign_origin_and_host(server):
    with pytest.raises(InvalidStatus) as e:
        connect(ws_url(server), origin="http://evil.example").close()
    assert e.value.response.status_code == 403
    with pytest.raises(InvalidStatus):
        connect(ws_url(server), additional_headers={"Host": "evil.example"}).close()


def messages(ws, n=2):
    out = []
    for _ in range(n):
        m = ws.recv(timeout=10)
        out.append(json.loads(m) if isinstance(m, str) else m)
    return out


def test_websocket_with_token_gets_the_document(server):
    with connect(ws_url(server), origin=server.origin) as ws:
        state, render = messages(ws)
        assert state["type"] == "state" and state["items"] == DOC["items"]
        assert isinstance(render, bytes)


@pytest.mark.parametrize("name", ["../outside.svg", "/etc/passwd", "sub/../../outside.svg",
                                  "C:\\\\windows\\\\x.svg"])
def test_changes_naming_files_outside_the_folder_are_refused(server, name):
    before = server.doc.read_bytes()
    with connect(ws_url(server), origin=server.origin) as ws:
        messages(ws)
        for change in ({"kind": "stroke", "name": "x", "definition": {"svg": name}},
                       {"kind": "add", "items": [{"type": "image", "href": name, "x": 0,
                                                  "y": 0, "width": 5, "height": 5}]}):
            ws.send(json.dumps({"op": "change", "change": change}))
            reply = json.loads(ws.recv(timeout=10))
            assert reply["type"] == "error" and "document's folder" in reply["message"]
    assert server.doc.read_bytes() == before


@pytest.mark.parametrize("path", ["/static/../../etc/passwd", "/static/..%2F..%2Fetc%2Fpasswd",
                                  "/static/%2e%2e/session.py", "/static/engine.py"])
def test_static_files_are_only_the_page(server, path):
    r = get(server, path)
    assert r.status_code == 404
    assert b"root:" not in r.content and b"import" not in r.content


def test_import_name_cannot_leave_the_folder(server):
    svg = (server.doc.parent.parent / "outside.svg").read_bytes()
    r = httpx.post(server.origin + "/import", params={"token": server.token,
                                                      "name": "../../escape"}, content=svg)
    assert r.status_code == 422
    assert not (server.doc.parent.parent.parent / "escape.svg").exists()


def test_upload_size_is_bounded(server):
    body = b"<svg xmlns='http://www.w3.org/2000/svg'>" + b" " * MAX_UPLOAD + b"</svg>"
    r = httpx.post(server.origin + "/import", params={"token": server.token, "name": "big"},
                   content=body)
    assert r.status_code == 413
    assert "big" not in read_doc(server.doc).get("strokes", {})

    def chunks():  # no Content-Length: counted while reading
        for _ in range(MAX_UPLOAD // 65536 + 2):
            yield b" " * 65536

    r = httpx.post(server.origin + "/import", params={"token": server.token, "name": "big"},
                   content=chunks())
    assert r.status_code == 413


def test_content_security_policy(server):
    r = get(server, "/")
    csp = r.headers["content-security-policy"]
    assert "script-src 'self'" in csp and "unsafe-inline" not in csp and "unsafe-eval" not in csp
    assert "default-src 'none'" in csp
    assert r.headers["x-content-type-options"] == "nosniff"
    assert r.headers["referrer-policy"] == "no-referrer"
    assert b"<script>" not in r.content and b"onclick=" not in r.content
    refs = re.findall(r'(?:src|href)="([^"]*)"', r.text)
    assert refs and all(u.startswith(("/", "data:")) for u in refs)  # nothing from the network
