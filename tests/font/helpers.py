"""Oracles for built fonts: the OpenType sanitizer, fontTools, HarfBuzz, and
rasterised areas compared with the engine's own rendering."""

from __future__ import annotations

import numpy as np
import ots
import skia
import uharfbuzz as hb
from fontTools.pens.basePen import BasePen
from fontTools.ttLib import TTFont

BAR = {"type": "polygon", "points": [[0, -5], [100, -5], [100, 5], [0, 5]]}
BOLD_BAR = {"type": "polygon", "points": [[0, -9], [100, -9], [100, 9], [0, 9]]}
ROUND_END = {"type": "path", "d": "M 100 -5 C 103 -5 105 -3 105 0 C 105 3 103 5 100 5 Z"}
BOLD_END = {"type": "path", "d": "M 100 -9 C 106 -9 109 -5 109 0 C 109 5 106 9 100 9 Z"}


def bar(flesh):
    return {"backbone": [[0, 0], [100, 0]], "thickness": 10, "flesh": flesh}


def app(path, width=80, **kw):
    return {"type": "application", "stroke": "bar", "path": path, "width": width, **kw}


O_PATH = ("M 300 -450 C 450 -450 550 -350 550 -225 C 550 -100 450 0 300 0 "
          "C 150 0 50 -100 50 -225 C 50 -350 150 -450 300 -450")


def small_design() -> dict:
    """Four glyphs: a stem, a ring, a cross (overlaps) and a space; a bold master."""
    return {
        "skeletal_font": 1,
        "info": {"familyName": "Skeletal Test", "unitsPerEm": 1000},
        "strokes": {"bar": bar([BAR, ROUND_END])},
        "axes": {"wght": {"name": "Weight", "minimum": 400, "default": 400, "maximum": 700}},
        "masters": {"Regular": {"location": {"wght": 400}},
                    "Bold": {"location": {"wght": 700}, "strokes": {"bar": bar([BOLD_BAR,
                                                                                BOLD_END])}}},
        "glyphs": {
            "l": {"unicode": [ord("l")], "advance": 300, "items": [app("M 150 -700 L 150 0")]},
            "o": {"unicode": ["o"], "advance": 600, "items": [app(O_PATH)]},
            "x": {"unicode": [ord("x")], "advance": 500,
                  "items": [app("M 60 -450 L 440 0", 100), app("M 440 -450 L 60 0", 100)]},
            "space": {"unicode": [32], "advance": 250},
        },
    }


def sanitize(path, tmp_path) -> None:
    """The OpenType sanitizer accepts the font (raises with its report if not)."""
    out = tmp_path / ("ots-" + path.name)
    result = ots.sanitize(str(path), str(out), capture_output=True)
    assert result.returncode == 0, result.stderr.decode()


def shaped(path, text: str, location: dict | None = None) -> list[tuple[str, int]]:
    face = hb.Face(hb.Blob.from_file_path(str(path)))
    font = hb.Font(face)
    if location:
        font.set_variations(location)
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf)
    order = TTFont(str(path)).getGlyphOrder()
    return [(order[i.codepoint], p.x_advance)
            for i, p in zip(buf.glyph_infos, buf.glyph_positions, strict=True)]


#: Straight pieces per curve segment when a font's glyph is drawn for comparison: the
#: curves are flattened here (chord error below 0.01 unit for these glyphs), since
#: skia's own non-antialiased flattening of cubics strays by a good part of a pixel.
CURVE_PIECES = 128


class _Pen(BasePen):
    """Font y up → design y down; curves as polylines of ``CURVE_PIECES`` pieces."""

    def __init__(self, glyphset):
        super().__init__(glyphset)
        self.path = skia.Path()

    def _moveTo(self, p):
        self.path.moveTo(p[0], -p[1])

    def _lineTo(self, p):
        self.path.lineTo(p[0], -p[1])

    def _curveToOne(self, a, b, c):
        t = np.arange(1, CURVE_PIECES + 1)[:, None] / CURVE_PIECES
        p0, a, b, c = (np.array(q, dtype=float) for q in (self._getCurrentPoint(), a, b, c))
        s = 1 - t
        self._polyline(s ** 3 * p0 + 3 * s * s * t * a + 3 * s * t * t * b + t ** 3 * c)

    def _qCurveToOne(self, a, b):
        t = np.arange(1, CURVE_PIECES + 1)[:, None] / CURVE_PIECES
        p0, a, b = (np.array(q, dtype=float) for q in (self._getCurrentPoint(), a, b))
        s = 1 - t
        self._polyline(s * s * p0 + 2 * s * t * a + t * t * b)

    def _polyline(self, pts):
        for x, y in pts:
            self.path.lineTo(float(x), -float(y))

    def _closePath(self):
        self.path.close()


def font_glyph_path(font: TTFont, name: str, location=None) -> skia.Path:
    """A glyph of the binary drawn through a fontTools pen, in design coordinates."""
    glyphset = font.getGlyphSet(location=location) if location else font.getGlyphSet()
    pen = _Pen(glyphset)
    glyphset[name].draw(pen)
    return pen.path


def picture_paths(picture) -> list[skia.Path]:
    """The engine's rendering: one nonzero/even-odd skia path per filled shape."""
    out = []
    for s, info in enumerate(picture.shapes):
        if info.style.fill is None:
            continue
        path = skia.Path()
        path.setFillType(skia.PathFillType.kEvenOdd if info.style.fill_rule == "evenodd"
                         else skia.PathFillType.kWinding)
        for ring, _ in picture.rings_of(s):
            path.addPoly([skia.Point(*map(float, q)) for q in ring], True)
        out.append(path)
    return out


BOX = (-200, -1100, 1400, 400)  # x0, y0, x1, y1 of the raster, design units


def mask(paths, box=BOX, scale: float = 1.0) -> np.ndarray:
    x0, y0, x1, y1 = box
    w, h = int((x1 - x0) * scale), int((y1 - y0) * scale)
    surface = skia.Surface(w, h)
    canvas = surface.getCanvas()
    canvas.clear(skia.ColorTRANSPARENT)
    canvas.scale(scale, scale)
    canvas.translate(-x0, -y0)
    paint = skia.Paint(AntiAlias=False, Color=skia.ColorBLACK)
    for p in paths:
        canvas.drawPath(p, paint)
    return surface.makeImageSnapshot().toarray()[..., 3] > 0


def iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 1.0
