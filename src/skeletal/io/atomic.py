"""Writing output files so that none is ever left half-written."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path


def write_atomic(path: str | os.PathLike, data: str | bytes | Iterable[str | bytes]) -> None:
    """Write ``data`` to ``path``: all of it or, on any failure, nothing.

    ``data`` is text (written as UTF-8), bytes, or an iterable of such chunks
    (consumed while writing, so a generator that raises aborts the write). The
    bytes go to a new temporary file in the same directory, which is flushed,
    synced and then renamed over ``path`` with :func:`os.replace`; on any
    error (including ``KeyboardInterrupt``) the temporary is removed and the
    error propagates, leaving ``path`` as it was. A new file gets the usual
    permissions (``0o666`` less the umask); a replaced one keeps its mode.
    """
    target = Path(path)
    folder = target.parent
    mode = 0o666
    try:
        mode = os.stat(target).st_mode & 0o7777
        keep_mode = True
    except FileNotFoundError:
        keep_mode = False
    fd, tmp = _create_temporary(folder, target.name, mode)
    try:
        with os.fdopen(fd, "wb") as fh:
            for chunk in _chunks(data):
                fh.write(chunk)
            fh.flush()
            os.fsync(fh.fileno())
        if keep_mode:
            os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _sync_directory(folder)


def _create_temporary(folder: Path, name: str, mode: int) -> tuple[int, Path]:
    """A new, exclusively created file ``.NAME.XXXX.tmp`` in ``folder`` (umask applies)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = folder / f".{name}.{os.urandom(4).hex()}.tmp"
        try:
            return os.open(tmp, flags, mode), tmp
        except FileExistsError:
            continue


def _chunks(data) -> Iterable[bytes]:
    if isinstance(data, str):
        yield data.encode("utf-8")
    elif isinstance(data, (bytes, bytearray, memoryview)):
        yield bytes(data)
    else:
        for chunk in data:
            if isinstance(chunk, str):
                yield chunk.encode("utf-8")
            elif isinstance(chunk, (bytes, bytearray, memoryview)):
                yield bytes(chunk)
            else:
                raise TypeError(f"expected str or bytes chunks, got {type(chunk).__name__}")


def _sync_directory(folder: Path) -> None:
    """Make the rename durable where the platform allows it (best effort)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
