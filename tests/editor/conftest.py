"""Fixtures for the editor: a real ``skeletal edit`` server and a real browser.

The server runs as a subprocess (``python -m skeletal edit DOC --no-browser``)
so that tests see exactly what a user gets, including the first stdout line
and ``kill -9``. The browser is Debian's chromium driven by Playwright
(``make system-deps`` installs it); without it the browser tests are skipped.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--no-first-run"]


class Server:
    """One ``skeletal edit`` process: ``url`` (with token), ``port``, ``token``."""

    def __init__(self, doc: Path, port: int | None = None):
        self.doc = Path(doc)
        args = [sys.executable, "-m", "skeletal", "edit", str(doc), "--no-browser"]
        if port:
            args += ["--port", str(port)]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        self.url = self.proc.stdout.readline().strip()
        if not self.url.startswith("http://127.0.0.1:"):
            self.proc.kill()
            raise RuntimeError(f"no URL from skeletal edit: {self.url!r} "
                               f"{self.proc.stderr.read()}")
        parts = urlsplit(self.url)
        self.port = parts.port
        self.token = parts.query.split("=", 1)[1]
        self.origin = f"http://127.0.0.1:{self.port}"
        self._wait()

    def _wait(self):
        import socket

        for _ in range(200):
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=0.1).close()
                return
            except OSError:
                time.sleep(0.05)

    def kill9(self):
        os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(5)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self.proc.stdout.close()
        self.proc.stderr.close()


@pytest.fixture(scope="module")
def start_server():
    """A factory of servers, all stopped at the end of the module."""
    servers = []

    def start(doc, port=None) -> Server:
        s = Server(doc, port)
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.stop()


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.skip("Debian's chromium is not installed (make system-deps installs it)")
    playwright = pytest.importorskip("playwright.sync_api")
    with playwright.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=LAUNCH_ARGS, headless=True)
        yield b
        b.close()


def read_doc(path: Path) -> dict:
    return json.loads(Path(path).read_text())


def wait_for(predicate, timeout: float = 5.0, step: float = 0.02):
    """Poll ``predicate`` until it returns a true value (returned) or time runs out."""
    end = time.monotonic() + timeout
    while True:
        try:
            value = predicate()
        except (FileNotFoundError, KeyError):  # the document is not written yet
            value = None
        if value:
            return value
        if time.monotonic() > end:
            raise AssertionError("timed out waiting")
        time.sleep(step)
