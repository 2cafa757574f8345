"""Atomic writes: the whole file or nothing, and never a temporary left behind."""

import os
import stat
from pathlib import Path

import pytest

from skeletal.io.atomic import write_atomic


def listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_writes_text_and_bytes(tmp_path):
    write_atomic(tmp_path / "a.svg", "<svg>é</svg>")
    write_atomic(str(tmp_path / "b.png"), b"\x89PNG\r\n")
    write_atomic(tmp_path / "c.txt", (s for s in ["one\n", b"two\n"]))
    assert (tmp_path / "a.svg").read_bytes() == "<svg>é</svg>".encode()
    assert (tmp_path / "b.png").read_bytes() == b"\x89PNG\r\n"
    assert (tmp_path / "c.txt").read_bytes() == b"one\ntwo\n"
    assert listing(tmp_path) == ["a.svg", "b.png", "c.txt"]


def test_replaces_existing_file_and_keeps_its_mode(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    os.chmod(target, 0o640)
    write_atomic(target, "new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640
    assert listing(tmp_path) == ["out.json"]


def test_new_file_gets_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "x", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "x").st_mode) == 0o644


def failing_chunks():
    yield "partial output "
    raise RuntimeError("renderer failed")


def test_failing_generator_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError, match="renderer failed"):
        write_atomic(tmp_path / "out.svg", failing_chunks())
    assert listing(tmp_path) == []


def test_failing_generator_keeps_old_content(tmp_path):
    target = tmp_path / "out.svg"
    target.write_text("previous")
    with pytest.raises(RuntimeError):
        write_atomic(target, failing_chunks())
    assert target.read_text() == "previous"
    assert listing(tmp_path) == ["out.svg"]


def test_failing_rename_removes_temporary(tmp_path, monkeypatch):
    def refuse(src, dst):
        raise OSError("disk says no")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(OSError, match="disk says no"):
        write_atomic(tmp_path / "out.png", b"data")
    assert listing(tmp_path) == []


def test_bad_chunk_type_leaves_nothing(tmp_path):
    with pytest.raises(TypeError):
        write_atomic(tmp_path / "out.txt", ["ok", 3])
    assert listing(tmp_path) == []


def test_target_is_a_directory(tmp_path):
    (tmp_path / "sub").mkdir()
    with pytest.raises(OSError):
        write_atomic(tmp_path / "sub", "x")
    assert listing(tmp_path) == ["sub"]
    assert listing(tmp_path / "sub") == []


def test_missing_or_unusable_directory(tmp_path):
    with pytest.raises(OSError):
        write_atomic(tmp_path / "missing" / "out.svg", "x")
    (tmp_path / "file").write_text("")
    with pytest.raises(OSError):
        write_atomic(tmp_path / "file" / "out.svg", "x")
    assert listing(tmp_path) == ["file"]


def test_non_writable_directory(tmp_path, monkeypatch):
    """A folder the writer may not create files in: ``PermissionError``, nothing left.

    Permissions do not bind the superuser (CI runs as root), so the refusal is the
    kernel's answer made by hand: creating any file in the locked folder fails with
    EACCES, as ``open(2)`` does for an ordinary user in a mode 0555 folder.
    """
    folder = tmp_path / "locked"
    folder.mkdir()
    (folder / "out.svg").write_text("before")
    real_open = os.open

    def refusing_open(path, flags, *args, **kwargs):
        if Path(path).parent == folder and flags & os.O_CREAT:
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", refusing_open)
    with pytest.raises(PermissionError):
        write_atomic(folder / "out.svg", "x")
    assert listing(folder) == ["out.svg"]
    assert (folder / "out.svg").read_text() == "before"  # the old file is untouched


def test_failing_sync_removes_temporary(tmp_path, monkeypatch):
    def no_space(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", no_space)
    with pytest.raises(OSError, match="No space"):
        write_atomic(tmp_path / "out.svg", "x" * 10_000)
    assert listing(tmp_path) == []


def test_refused_creation_leaves_nothing(tmp_path, monkeypatch):
    real_open = os.open

    def refuse(path, flags, mode=0o777, **kw):
        if os.fspath(path).startswith(os.fspath(tmp_path)):
            raise PermissionError(13, "Permission denied", os.fspath(path))
        return real_open(path, flags, mode, **kw)

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(PermissionError):
        write_atomic(tmp_path / "out.svg", "x")
    monkeypatch.undo()
    assert listing(tmp_path) == []
