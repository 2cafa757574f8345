"""``skeletal edit`` on the command line: bad arguments end in one line and exit 2."""

from __future__ import annotations

import socket
import subprocess
import sys

import pytest


def edit(*args):
    return subprocess.run([sys.executable, "-m", "skeletal", "edit", *args, "--no-browser"],
                          capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize(("name", "expected"), [
    ("drawing.txt", "expected a document ending in .json"),
    ("no/such/folder/d.json", "its folder does not exist"),
    (".", "expected a document ending in .json"),
])
def test_bad_documents(tmp_path, name, expected):
    r = edit(str(tmp_path / name))
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("skeletal: error: ") and r.stderr.count("\n") == 1
    assert expected in r.stderr and "Traceback" not in r.stderr


def test_a_folder_named_like_a_document(tmp_path):
    (tmp_path / "d.json").mkdir()
    r = edit(str(tmp_path / "d.json"))
    assert r.returncode == 2 and "expected a regular file" in r.stderr


def test_bad_or_busy_port(tmp_path):
    r = edit(str(tmp_path / "d.json"), "--port", "70000")
    assert r.returncode == 2 and "--port" in r.stderr
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        r = edit(str(tmp_path / "d.json"), "--port", str(busy.getsockname()[1]))
    assert r.returncode == 2 and "--port" in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "d.json").exists()
