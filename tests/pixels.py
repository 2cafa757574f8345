"""Decoding output files into pixels, and renderers the project did not write.

PNG is decoded by Pillow, SVG rasterised by resvg (resvg-py), PDF by poppler's
``pdftoppm``. Images are ``(h, w, 4)`` float RGBA, unpremultiplied, 0..255.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import resvg_py
from PIL import Image

needs_pdftoppm = pytest.mark.skipif(
    shutil.which("pdftoppm") is None,
    reason="pdftoppm (Debian package poppler-utils) is not installed; make system-deps",
)


def decode_png(data: bytes) -> np.ndarray:
    """The pixels of PNG ``data`` (raises if it is not a PNG Pillow can read whole)."""
    with Image.open(io.BytesIO(data)) as image:
        assert image.format == "PNG"
        image.load()
        return np.asarray(image.convert("RGBA"), dtype=np.float64)


def resvg_pixels(svg: str | bytes, width: int, height: int) -> np.ndarray:
    """``svg`` drawn by resvg into ``width`` × ``height`` pixels."""
    text = svg.decode("utf-8") if isinstance(svg, bytes) else svg
    return decode_png(bytes(resvg_py.svg_to_bytes(svg_string=text, width=width, height=height,
                                                  skip_system_fonts=True)))


def pdf_pixels(pdf: bytes, tmp_path: Path, dpi: float = 72.0) -> np.ndarray:
    """The first page of ``pdf`` rasterised by pdftoppm at ``dpi`` (72: one pixel per point)."""
    src = tmp_path / "page.pdf"
    src.write_bytes(pdf)
    subprocess.run(["pdftoppm", "-png", "-r", f"{dpi:g}", "-singlefile", str(src),
                    str(tmp_path / "page")], check=True, capture_output=True, timeout=60)
    return decode_png((tmp_path / "page.png").read_bytes())


def over_white(rgba: np.ndarray) -> np.ndarray:
    """RGB ``(h, w, 3)`` of the image composited over white (0..255)."""
    alpha = rgba[..., 3:4] / 255.0
    return rgba[..., :3] * alpha + 255.0 * (1.0 - alpha)


def ink(rgba: np.ndarray, level: float = 128.0) -> np.ndarray:
    """Where the image, over white, is darker than ``level`` in some channel."""
    return over_white(rgba).min(axis=2) < level


def ink_box(rgba: np.ndarray, level: float = 128.0) -> tuple[int, int, int, int]:
    """``(x0, y0, x1, y1)`` pixel bounds (inclusive) of the ink; fails on a blank image."""
    ys, xs = np.nonzero(ink(rgba, level))
    assert len(xs), "the image is blank"
    return int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())


def mismatch(a: np.ndarray, b: np.ndarray, level: float = 128.0) -> float:
    """The share of inked pixels (in either) that only one of the images inks."""
    assert a.shape[:2] == b.shape[:2], (a.shape, b.shape)
    ia, ib = ink(a, level), ink(b, level)
    either = (ia | ib).sum()
    return float((ia ^ ib).sum() / either) if either else 0.0
