"""Reading input files safely: regular files of bounded size only (DESIGN §9).

A document, an SVG stroke definition, an image or a font is read with
:func:`read_input`, which opens the file without blocking (a FIFO never
hangs the reader), refuses anything that is not a regular file (FIFOs,
devices such as ``/dev/zero``, sockets, directories) and refuses files larger
than the limit of their kind before reading them — and reads at most that
many bytes, should the file grow meanwhile.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from skeletal.errors import InputFileError

MB = 1 << 20
#: Largest input file of each kind, in bytes.
MAX_FILE_BYTES = {"JSON": 64 * MB, "SVG": 64 * MB, "image": 64 * MB, "font": 128 * MB}

_KINDS = {
    stat.S_IFDIR: "a directory", stat.S_IFIFO: "a FIFO (named pipe)",
    stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
    stat.S_IFSOCK: "a socket",
}


def read_input(path: str | os.PathLike, kind: str) -> bytes:
    """The bytes of the regular file ``path``; ``kind`` (``"JSON"``, ``"SVG"``,
    ``"image"`` or ``"font"``) names the file in messages and picks its size limit.

    Raises :class:`~skeletal.errors.InputFileError` whose place is the file name
    for a missing or unreadable file, a non-regular file or one too large.
    """
    name = str(path)
    limit = MAX_FILE_BYTES[kind]
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise InputFileError(f"cannot read the {kind} file: {e.strerror or e}", name) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            what = _KINDS.get(stat.S_IFMT(info.st_mode), "not a regular file")
            raise InputFileError(f"expected a regular {kind} file, got {what}", name)
        if info.st_size > limit:
            raise InputFileError(f"expected a {kind} file of at most {limit // MB} MB, got "
                             f"{info.st_size / MB:.1f} MB", name)
        data = _read_at_most(fd, limit + 1)
    except OSError as e:
        raise InputFileError(f"cannot read the {kind} file: {e.strerror or e}", name) from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise InputFileError(f"expected a {kind} file of at most {limit // MB} MB; it grew "
                         "while being read", name)
    return data


def _read_at_most(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left > 0:
        chunk = os.read(fd, min(left, 4 * MB))
        if not chunk:
            break
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def resolve(name: str, base_dir: str | os.PathLike | None) -> Path:
    """``name`` relative to ``base_dir`` (or the working directory)."""
    return Path(name) if base_dir is None else Path(base_dir) / name
