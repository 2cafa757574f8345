"""What the editor lets a request do: the token, the ``Host`` check, the
security headers, and which files a change may name.

Every HTTP and WebSocket request must carry the per-run token (query
``token=`` or the cookie the page gets with it) and a ``Host`` of
``127.0.0.1:PORT`` or ``localhost:PORT`` (DNS rebinding); WebSocket
handshakes must also come from the page's own origin. Changes sent by the
page may reference only files inside the document's folder.
"""

from __future__ import annotations

import secrets
from pathlib import Path, PurePosixPath, PureWindowsPath
from urllib.parse import parse_qs

from skeletal.errors import InputError

COOKIE = "skeletal_token"
#: Largest request body (SVG import) and WebSocket message accepted, bytes.
MAX_UPLOAD = 4 * 1024 * 1024
MAX_MESSAGE = 16 * 1024 * 1024


def new_token() -> str:
    """A fresh unguessable token (32 URL-safe characters)."""
    return secrets.token_urlsafe(24)


def cookie_name(port: int) -> str:
    """The token cookie of the editor on ``port`` (cookies are shared across ports)."""
    return f"{COOKIE}_{port}"


def allowed_hosts(port: int) -> frozenset[str]:
    return frozenset({f"127.0.0.1:{port}", f"localhost:{port}"})


def content_security_policy(port: int) -> str:
    """Scripts, styles and everything else from the page's own origin only; no inline script."""
    sockets = " ".join(f"ws://{h}" for h in sorted(allowed_hosts(port)))
    return ("default-src 'none'; script-src 'self'; style-src 'self'; "
            "img-src 'self' data: blob:; font-src 'self'; "
            f"connect-src 'self' {sockets}; base-uri 'none'; form-action 'none'; "
            "frame-ancestors 'none'")


def _headers(scope) -> dict[str, str]:
    return {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}


def _cookie(header: str, name: str) -> str | None:
    for part in header.split(";"):
        key, _, value = part.strip().partition("=")
        if key == name:
            return value
    return None


def refusal(scope, token: str, port: int) -> tuple[int, str] | None:
    """``(status, reason)`` when an ASGI request must be refused, else ``None``."""
    headers = _headers(scope)
    hosts = allowed_hosts(port)
    if headers.get("host") not in hosts:
        return 421, "unexpected Host header"
    query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
    given = (query.get("token") or [None])[0] or _cookie(headers.get("cookie", ""),
                                                            cookie_name(port))
    if not (given and secrets.compare_digest(given.encode(), token.encode())):
        return 403, "missing or wrong token"
    if scope["type"] == "websocket":
        origin = headers.get("origin")
        if origin is not None and origin not in {f"http://{h}" for h in hosts}:
            return 403, "unexpected Origin"
    return None


def inside(base: Path, name: str, pointer: str) -> Path:
    """``base / name`` when the relative ``name`` stays inside ``base``; else ``InputError``."""
    if not isinstance(name, str) or not name or "\x00" in name:
        raise InputError("expected a file name", pointer)
    if PurePosixPath(name).is_absolute() or PureWindowsPath(name).is_absolute() \
            or PureWindowsPath(name).drive:
        raise InputError(f"refused {name!r}: files must be inside the document's folder",
                         pointer)
    root = base.resolve()
    target = (root / name).resolve()
    if not target.is_relative_to(root):
        raise InputError(f"refused {name!r}: files must be inside the document's folder",
                         pointer)
    return target


def check_references(data: dict, base: Path) -> None:
    """Every file a document names (SVG definitions, images) lies inside ``base``."""
    for name, definition in (data.get("strokes") or {}).items():
        if isinstance(definition, dict) and "svg" in definition:
            inside(base, definition["svg"], f"/strokes/{name}/svg")
    stack = [("", data.get("items")), ("/strokes", data.get("strokes"))]
    while stack:
        pointer, value = stack.pop()
        if isinstance(value, dict):
            href = value.get("href")
            if value.get("type") == "image" and isinstance(href, str) \
                    and not href.startswith("data:"):
                inside(base, href, pointer + "/href")
            stack.extend((f"{pointer}/{k}", v) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((f"{pointer}/{i}", v) for i, v in enumerate(value))
