"""Real drawings as strokes, against resvg's rendering of the original SVG.

Each drawing is read as a stroke and applied along its own backbone at its
own thickness (the identity application), drawn to PNG (and through our SVG
and PDF output), and compared with resvg drawing the original file: the
coverage masks (alpha > 1/2) must overlap with IoU ≥ 0.97 and the mean colour
error over the picture (composited on white, RGB) must be ≤ 6/255.

resvg-py reads ``pt`` lengths as invalid, so ``pt`` lengths in an original
are rewritten as the same length in px (×4/3) before resvg draws it; the
root gets a viewBox-sized width and height (our import reads user units).
"""

from __future__ import annotations

import gzip
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import resvg_py
import skia
import svgelements as se

from skeletal.deform.apply import apply
from skeletal.geometry.path import Subpath
from skeletal.io.svg_import import parse_svg_stroke, parse_xml
from skeletal.model import Application
from skeletal.render.raster import render_pdf, render_png
from skeletal.render.svg import picture_to_svg

DATA = Path(__file__).parent.parent / "data" / "drawings"
INKSCAPE = Path("/usr/share/inkscape/examples")
OWN = ["gradients.svg", "clips.svg", "effects.svg", "bbox-units.svg"]
#: Inkscape's examples checked when installed, with the scale they are drawn at.
EXAMPLES = {"glass.svg": 2.0, "car.svgz": 0.5, "gallardo.svgz": 0.3}
IOU, COLOUR = 0.97, 6.0


def _read(path: Path) -> bytes:
    data = path.read_bytes()
    return gzip.decompress(data) if path.suffix == ".svgz" else data


def _view_box(root: ET.Element) -> list[float]:
    if root.get("viewBox"):
        return [float(v) for v in re.split(r"[\s,]+", root.get("viewBox").strip())]
    return [0.0, 0.0, float(se.Length(root.get("width")).value()),
            float(se.Length(root.get("height")).value())]


def _pixels(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    return image.toarray(colorType=skia.kRGBA_8888_ColorType,
                         alphaType=skia.kPremul_AlphaType).astype(np.float64)


def _reference(data: bytes, box: list[float], scale: float) -> np.ndarray:
    root = parse_xml(data, "original")
    root.set("viewBox", " ".join(repr(v) for v in box))
    root.set("width", repr(box[2] * scale))
    root.set("height", repr(box[3] * scale))
    text = ET.tostring(root, encoding="unicode")
    text = re.sub(r"(\d*\.?\d+)pt\b", lambda m: f"{float(m.group(1)) * 4 / 3!r}px", text)
    return _pixels(bytes(resvg_py.svg_to_bytes(svg_string=text)))


def _identity(data: bytes, where: str):
    stroke = parse_svg_stroke(data, where)
    app = Application(stroke, Subpath.polyline(stroke.backbone), width=stroke.thickness)
    return apply(app)


def _compare(ours: np.ndarray, ref: np.ndarray, opaque: bool = False) -> tuple[float, float]:
    """Mask IoU and mean colour error; ``opaque``: ``ours`` was drawn on white (PDF
    pages), so both masks are the pixels at least 1/8 inked (some channel more than
    32 levels below white)."""
    h, w = min(ours.shape[0], ref.shape[0]), min(ours.shape[1], ref.shape[1])
    a, b = ours[:h, :w], ref[:h, :w]

    def on_white(x):
        return x[..., :3] + 255.0 - x[..., 3:4]

    if opaque:
        ma = (255.0 - on_white(a)).max(axis=2) > 32
        mb = (255.0 - on_white(b)).max(axis=2) > 32
    else:
        ma, mb = a[..., 3] > 127, b[..., 3] > 127
    iou = (ma & mb).sum() / max((ma | mb).sum(), 1)
    return float(iou), float(np.abs(on_white(a) - on_white(b)).mean())


def _check(path: Path, scale: float, outputs=("png",)) -> None:
    data = _read(path)
    box = _view_box(parse_xml(data, str(path)))
    picture = _identity(data, str(path)).transformed([[1, 0, -box[0]], [0, 1, -box[1]]])
    canvas = {"width": box[2], "height": box[3]}
    ref = _reference(data, box, scale)
    for kind in outputs:
        if kind == "png":
            ours = _pixels(render_png(picture, canvas, scale=scale))
        elif kind == "svg":
            svg = picture_to_svg(picture, canvas)
            ours = _pixels(bytes(resvg_py.svg_to_bytes(svg_string=svg, zoom=scale)))
        else:
            ours = _pdf_pixels(render_pdf(picture, canvas, scale=scale))
        iou, error = _compare(ours, ref, opaque=kind == "pdf")
        assert iou >= IOU, f"{path.name} ({kind}): mask IoU {iou:.4f}"
        assert error <= COLOUR, f"{path.name} ({kind}): mean colour error {error:.2f}/255"


def _pdf_pixels(pdf: bytes) -> np.ndarray:
    with __import__("tempfile").TemporaryDirectory() as tmp:
        src = Path(tmp) / "page.pdf"
        src.write_bytes(pdf)
        subprocess.run(["pdftoppm", "-png", "-r", "72", "-singlefile", str(src),
                        str(Path(tmp) / "page")], check=True, capture_output=True)
        return _pixels((Path(tmp) / "page.png").read_bytes())


@pytest.mark.parametrize("name", OWN)
def test_own_drawings_match_resvg(name):
    _check(DATA / name, 2.0, ("png", "svg"))


@pytest.mark.skipif(shutil.which("pdftoppm") is None,
                    reason="pdftoppm (Debian package poppler-utils) is not installed")
@pytest.mark.parametrize("name", OWN)
def test_own_drawings_in_pdf_match_resvg(name):
    _check(DATA / name, 1.0, ("pdf",))


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_inkscape_examples_match_resvg(name):
    path = INKSCAPE / name
    if not path.is_file():
        pytest.skip(f"{path} is not installed (Debian package inkscape)")
    _check(path, EXAMPLES[name])
