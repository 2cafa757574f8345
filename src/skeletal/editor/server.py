"""The editor's HTTP routes and WebSocket protocol (DESIGN §5).

Routes (all behind :mod:`skeletal.editor.guard`): ``/`` the page (sets the
token cookie), ``/static/NAME`` the page's files, ``/thumbnail?stroke=NAME``,
``/export?format=svg|png|pdf`` (the CLI's writers), ``POST /import?name=NAME``
(an SVG stroke, written beside the document), ``/ws`` the WebSocket.

WebSocket messages from the page are JSON objects with ``op``:
``change`` (a :func:`skeletal.editor.session.apply_change` object), ``undo``,
``redo``, ``preview`` (an item evaluated without keeping it), ``ink``
(pointer samples fitted into an application, previewed or added), and
``define`` (a stroke made from items). The server answers with JSON
``state`` messages (the document's items, palette, flags) and binary
``render``/``preview`` messages (:func:`skeletal.editor.engine.encode`);
a render names every item's key in order and carries only the pictures the
page does not have yet.
"""

from __future__ import annotations

import gc
import json
import math
import re
import time
import warnings
from importlib import resources
from pathlib import Path

from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse, Response

from skeletal.api import load, render_bytes
from skeletal.defaults import TOLERANCE
from skeletal.editor import guard, palette
from skeletal.editor.define import check_name, make_stroke
from skeletal.editor.engine import Engine, encode
from skeletal.editor.ink import ink_item
from skeletal.editor.session import Session
from skeletal.errors import InputError, SkeletalError, error_line
from skeletal.geometry.svgpath import parse_path
from skeletal.io.atomic import write_atomic
from skeletal.io.svg_import import parse_svg_stroke

MEDIA = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
         ".css": "text/css; charset=utf-8", ".svg": "image/svg+xml", ".png": "image/png"}
#: Range of the tolerance previews may ask for, page units (the low end is the default's).
PREVIEW_TOLERANCE = (TOLERANCE, 2.0)
EXPORTS = {"svg": "image/svg+xml", "png": "image/png", "pdf": "application/pdf"}


def static_files() -> dict[str, bytes]:
    """The page's files by name (read once; nothing else is ever served)."""
    folder = resources.files("skeletal.editor") / "static"
    return {e.name: e.read_bytes() for e in folder.iterdir()
            if e.is_file() and Path(e.name).suffix in MEDIA}


def preview_tolerance(message: dict) -> float | None:
    """The tolerance a preview asks for (page units, about half a screen pixel),
    within ``PREVIEW_TOLERANCE``; ``None`` (the document's) when it asks for none."""
    t = message.get("render_tolerance")
    if not isinstance(t, int | float) or isinstance(t, bool) or not math.isfinite(t):
        return None
    return min(max(float(t), PREVIEW_TOLERANCE[0]), PREVIEW_TOLERANCE[1])


def item_geometry(item) -> list | None:
    """The editable path of an item with SVG path data (an application's ``path``
    or a path shape's ``d``): ``[{"start", "segments": [[kind, c1x, c1y, c2x, c2y,
    x, y], ...], "closed"}]`` with kind 0 line, 1 cubic; ``None`` otherwise."""
    if not isinstance(item, dict):
        return None
    d = item.get("path") if item.get("type") == "application" else item.get("d")
    if not isinstance(d, str):
        return None
    try:
        subpaths = parse_path(d)
    except SkeletalError:
        return None
    return [{"start": sp.start.tolist(), "closed": sp.closed,
             "segments": [[int(k), *c.ravel().tolist()] for k, c in zip(sp.kinds, sp.ctrl,
                                                                        strict=True)]}
            for sp in subpaths]


def definition_summaries(session: Session) -> dict:
    """The editable keys of each document stroke (``backbone``, ``thickness``, ``anchors``)."""
    return {name: {k: d[k] for k in ("backbone", "thickness", "anchors", "svg") if k in d}
            for name, d in session.strokes.items() if isinstance(d, dict)}


class Connection:
    """One page: its socket and the item pictures it already holds."""

    def __init__(self, socket: WebSocket):
        self.socket = socket
        self.known: set[str] = set()
        #: When the message being handled was read off the socket (``time.time()``, s).
        self.received = 0.0


class Editor:
    """The state shared by every route: the session, the engine, the page's files."""

    def __init__(self, path: Path, token: str, port: int):
        self.session = Session(path)
        self.engine = Engine(self.session.base_dir, str(path))
        self.thumbnails = palette.Thumbnails(self.engine)
        self.token, self.port = token, port
        self.files = static_files()
        self.connections: set[Connection] = set()

    # -- messages -------------------------------------------------------------
    def state(self) -> dict:
        s = self.session
        return {"type": "state", "file": s.path.name, "readonly": s.readonly,
                "errors": s.errors, "canvas": s.canvas, "items": s.items,
                "paths": [item_geometry(item) for item in s.items],
                "palette": palette.entries(s.strokes), "definitions": definition_summaries(s),
                "canUndo": s.can_undo(),
                "canRedo": s.can_redo(), "revision": s.revision, "saved": s.exists}

    def rendered(self):
        s = self.session
        return [self.engine.render(item, i, s.strokes, s.canvas) for i, item in enumerate(s.items)]

    async def send_all(self, conn: Connection) -> None:
        await conn.socket.send_text(json.dumps(self.state()))
        parts = self.rendered()
        fresh, seen = [], set()
        for p in parts:
            if p.key not in conn.known and p.key not in seen:
                fresh.append(p)
                seen.add(p.key)
        conn.known = {p.key for p in parts}
        header = {"type": "render", "order": [p.key for p in parts],
                  "revision": self.session.revision}
        await conn.socket.send_bytes(encode(header, fresh))

    async def broadcast(self) -> None:
        for conn in list(self.connections):
            try:
                await self.send_all(conn)
            except (WebSocketDisconnect, RuntimeError):
                self.connections.discard(conn)

    async def handle(self, conn: Connection, message: dict) -> None:
        op = message.get("op")
        s = self.session
        if op == "change":
            s.change(message.get("change"))
            await self.broadcast()
        elif op in ("undo", "redo"):
            if (s.undo if op == "undo" else s.redo)():
                await self.broadcast()
        elif op == "preview":
            index = message.get("index")
            index = index if isinstance(index, int) else len(s.items)
            start, cpu = time.perf_counter(), time.process_time()
            part = self.engine.render(message.get("item"), index, s.strokes, s.canvas,
                                      preview_tolerance(message))
            # the engine's wall time, and its CPU time (all threads; on a loaded machine
            # the wall time includes waiting for a core); when the request was read and
            # its answer sent (epoch ms, the clock the page's performance.timeOrigin uses)
            header = {"type": "preview", "seq": message.get("seq"), "index": message.get("index"),
                      "channel": message.get("channel"),
                      "engine_ms": round(1e3 * (time.perf_counter() - start), 2),
                      "engine_cpu_ms": round(1e3 * (time.process_time() - cpu), 2),
                      "received_at": round(1e3 * conn.received, 3)}
            header["sent_at"] = round(1e3 * time.time(), 3)
            await conn.socket.send_bytes(encode(header, [part]))
        elif op == "ink":
            await self.ink(conn, message)
        elif op == "define":
            s.change(make_stroke(s.data, message))
            await self.broadcast()
        else:
            raise InputError(f"unknown op {op!r}", "op")

    async def ink(self, conn: Connection, message: dict) -> None:
        s = self.session
        stroke = message.get("stroke")
        if not isinstance(stroke, str):
            raise InputError("expected a stroke name", "stroke")
        width = message.get("width")
        item = ink_item(message.get("samples"), stroke,
                        width=width if isinstance(width, int | float) else None,
                        tolerance=message.get("tolerance", 1.0), pen=bool(message.get("pen")))
        if message.get("commit"):
            s.change({"kind": "add", "items": [item]})
            await self.broadcast()
            await conn.socket.send_text(json.dumps({"type": "added", "index": len(s.items) - 1,
                                                    "seq": message.get("seq")}))
            return
        part = self.engine.render(item, len(s.items), s.strokes, s.canvas,
                                  preview_tolerance(message))
        header = {"type": "preview", "seq": message.get("seq"), "index": None, "item": item,
                  "channel": message.get("channel")}
        await conn.socket.send_bytes(encode(header, [part]))

    def warm_up(self) -> None:
        """Bend one small stroke so that the first drawn stroke does not pay for loading
        the compiled kernels."""
        item = {"type": "application", "stroke": "library:tapered-ink",
                "path": "M 0 0 C 30 -20 60 20 90 0", "width": 10}
        self.engine.render(item, 0, {}, {"width": 100, "height": 100})

    # -- files ----------------------------------------------------------------
    def export(self, fmt: str) -> bytes:
        s = self.session
        doc = load(s.data, base_dir=s.base_dir, name=str(s.path))
        return render_bytes(doc, "." + fmt)

    def import_svg(self, name: str, data: bytes) -> dict:
        """Add the SVG stroke ``data`` as ``name``, written as ``NAME.svg`` beside the
        document (never over another file); returns its name and the importer's warnings."""
        s = self.session
        check_name(name, s.strokes)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            parse_svg_stroke(data, f"{name}.svg", name=name)
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-.") or "stroke"
        target, k = guard.inside(s.base_dir, f"{stem}.svg", "name"), 1
        while target.exists() and target.read_bytes() != data:
            k += 1
            target = guard.inside(s.base_dir, f"{stem}-{k}.svg", "name")
        write_atomic(target, data)
        s.change({"kind": "stroke", "name": name, "definition": {"svg": target.name}})
        return {"name": name, "file": target.name,
                "warnings": [" ".join(str(w.message).split()) for w in caught]}


class Guarded:
    """ASGI middleware: refuses requests without the token or with a foreign
    ``Host`` (see :mod:`skeletal.editor.guard`) and adds security headers."""

    def __init__(self, app, token: str, port: int):
        self.app, self.token, self.port = app, token, port
        self.headers = [(b"content-security-policy", guard.content_security_policy(port).encode()),
                        (b"x-content-type-options", b"nosniff"),
                        (b"referrer-policy", b"no-referrer"),
                        (b"cache-control", b"no-store"),
                        (b"x-frame-options", b"DENY")]

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        refused = guard.refusal(scope, self.token, self.port)
        if refused is not None and scope["type"] == "websocket":
            return await send({"type": "websocket.close", "code": 1008})
        if refused is not None:
            status, reason = refused
            await send({"type": "http.response.start", "status": status,
                        "headers": [(b"content-type", b"text/plain; charset=utf-8")]
                        + self.headers})
            return await send({"type": "http.response.body", "body": reason.encode()})

        async def with_headers(message):
            if message["type"] == "http.response.start":
                message = {**message, "headers": list(message.get("headers", [])) + self.headers}
            await send(message)

        return await self.app(scope, receive, with_headers)


def create_app(editor: Editor):
    """The ASGI application of ``editor`` (FastAPI wrapped in :class:`Guarded`)."""
    app = FastAPI(docs_url=None, redoc_url=None, openapi_url=None)
    cookie = guard.cookie_name(editor.port)

    @app.get("/")
    def page(request: Request):
        response = Response(editor.files["index.html"], media_type=MEDIA[".html"])
        response.set_cookie(cookie, editor.token, httponly=True, samesite="strict")
        return response

    @app.get("/static/{name}")
    def static(name: str):
        if name not in editor.files:
            return Response("not found", status_code=404, media_type="text/plain")
        return Response(editor.files[name], media_type=MEDIA[Path(name).suffix])

    @app.get("/thumbnail")
    def thumbnail(stroke: str):
        try:
            data = editor.thumbnails.svg(stroke, editor.session.strokes)
        except (SkeletalError, RecursionError) as e:
            return Response(error_line(e), status_code=404, media_type="text/plain")
        return Response(data, media_type=MEDIA[".svg"])

    @app.get("/export")
    def export(format: str = "svg"):
        if format not in EXPORTS:
            return Response("expected format svg, png or pdf", status_code=400)
        try:
            data = editor.export(format)
        except (SkeletalError, OSError) as e:
            return Response(error_line(e), status_code=422, media_type="text/plain")
        name = f"{editor.session.path.stem}.{format}"
        return Response(data, media_type=EXPORTS[format],
                        headers={"content-disposition": f'attachment; filename="{name}"'})

    @app.post("/import")
    async def import_svg(request: Request, name: str):
        body = await _upload(request)
        if body is None:
            return JSONResponse({"error": f"uploads are limited to {guard.MAX_UPLOAD} bytes"},
                                status_code=413)
        try:
            result = editor.import_svg(name, body)
        except (SkeletalError, OSError) as e:
            return JSONResponse({"error": error_line(e)}, status_code=422)
        await editor.broadcast()
        return JSONResponse(result)

    @app.websocket("/ws")
    async def socket(ws: WebSocket):
        await _serve_socket(editor, ws)

    return Guarded(app, editor.token, editor.port)


async def _upload(request: Request) -> bytes | None:
    """The request body, or ``None`` past ``guard.MAX_UPLOAD`` bytes (declared or sent)."""
    size = request.headers.get("content-length")
    if size is not None and (not size.isdigit() or int(size) > guard.MAX_UPLOAD):
        return None
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > guard.MAX_UPLOAD:
            return None
    return bytes(body)


async def _serve_socket(editor: Editor, ws: WebSocket) -> None:
    """One page's WebSocket: everything sent once, then its messages handled in order
    (a bad one answered with an ``error`` on its channel) until it disconnects."""
    await ws.accept()
    conn = Connection(ws)
    editor.connections.add(conn)
    try:
        await editor.send_all(conn)
        while True:
            text = await ws.receive_text()
            conn.received = time.time()
            channel = None
            try:
                message = json.loads(text)
                channel = message.get("channel") if isinstance(message, dict) else None
                if not isinstance(message, dict):
                    raise InputError("expected a JSON object", "message")
                await editor.handle(conn, message)
            except (SkeletalError, RecursionError, ValueError) as e:
                line = error_line(e) if isinstance(e, SkeletalError) else str(e)
                await ws.send_text(json.dumps({"type": "error", "message": line,
                                               "channel": channel}))
    except WebSocketDisconnect:
        pass
    finally:
        editor.connections.discard(conn)


def run(path: str, port: int | None = None, open_browser: bool = True) -> None:
    """Serve the editor for ``path`` on 127.0.0.1 until interrupted; the first
    stdout line is the page's URL with its token."""
    import socket as sockets
    import sys
    import webbrowser

    import uvicorn

    doc = Path(path)
    if doc.suffix.lower() != ".json":
        raise InputError("expected a document ending in .json", str(doc))
    if not doc.parent.resolve().is_dir():
        raise InputError("its folder does not exist", str(doc))
    if doc.exists() and not doc.is_file():
        raise InputError("expected a regular file", str(doc))
    sock = sockets.socket(sockets.AF_INET, sockets.SOCK_STREAM)
    sock.setsockopt(sockets.SOL_SOCKET, sockets.SO_REUSEADDR, 1)
    try:
        sock.bind(("127.0.0.1", port or 0))
    except OSError as e:
        raise InputError(f"cannot listen on 127.0.0.1:{port}: {e.strerror}", "--port") from None
    port = sock.getsockname()[1]
    editor = Editor(doc, guard.new_token(), port)
    editor.warm_up()
    # what is loaded by now (modules, compiled kernels, the document) lives as long as
    # the server: out of the collector's way, a full collection during a drag does not
    # walk it again
    gc.freeze()
    url = f"http://127.0.0.1:{port}/?token={editor.token}"
    print(url, flush=True)
    for line in editor.session.errors:
        print(f"skeletal: error: {line} (opened read-only)", file=sys.stderr, flush=True)
    # no per-message deflate: pictures are float32 arrays, and compressing them
    # costs more time than a loopback connection saves
    config = uvicorn.Config(create_app(editor), log_level="warning", ws_max_size=guard.MAX_MESSAGE,
                            ws_per_message_deflate=False, lifespan="off")
    server = uvicorn.Server(config)
    sock.listen(128)
    if open_browser:
        webbrowser.open(url)
    server.run(sockets=[sock])
