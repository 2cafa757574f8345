"""Specimens of built fonts: text shaped by HarfBuzz, glyphs drawn from the font
file itself through a fontTools pen, as PNG; and an HTML page that uses the
fonts through ``@font-face``."""

from __future__ import annotations

import html
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import skia
from fontTools.pens.basePen import BasePen
from fontTools.ttLib import TTFont

from skeletal.io.atomic import write_atomic

#: Specimen margins and line spacing, as fractions of the type size.
_MARGIN = 0.5
_LEADING = 1.3


class SkiaPathPen(BasePen):
    """A fontTools pen that draws into a ``skia.Path`` (font units, y up)."""

    def __init__(self, glyphset=None):
        super().__init__(glyphset)
        self.path = skia.Path()

    def _moveTo(self, p):
        self.path.moveTo(*p)

    def _lineTo(self, p):
        self.path.lineTo(*p)

    def _curveToOne(self, p1, p2, p3):
        self.path.cubicTo(*p1, *p2, *p3)

    def _qCurveToOne(self, p1, p2):
        self.path.quadTo(*p1, *p2)

    def _closePath(self):
        self.path.close()


def glyph_path(font: TTFont, name: str, location: dict | None = None) -> skia.Path:
    """The outline of glyph ``name`` (font units, y up), at a variable ``location``."""
    glyphset = font.getGlyphSet(location=location) if location else font.getGlyphSet()
    pen = SkiaPathPen(glyphset)
    glyphset[name].draw(pen)
    return pen.path


def shape(path: str | os.PathLike, text: str, location: dict | None = None):
    """``[(glyph name, x advance), ...]`` of ``text`` shaped by HarfBuzz (font units)."""
    import uharfbuzz as hb

    face = hb.Face(hb.Blob.from_file_path(str(path)))
    font = hb.Font(face)
    if location:
        font.set_variations(location)
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, {"kern": True, "liga": True})
    order = TTFont(str(path), lazy=True).getGlyphOrder()
    return [(order[i.codepoint], p.x_advance)
            for i, p in zip(buf.glyph_infos, buf.glyph_positions, strict=True)]


def specimen_png(path: str | os.PathLike, lines: Sequence[str], *, size: float = 96,
                 location: dict | None = None, width: int | None = None) -> bytes:
    """PNG bytes of ``lines`` set in the font at ``size`` pixels per em (black on white)."""
    font = TTFont(str(path))
    upm = font["head"].unitsPerEm
    k = size / upm
    shaped = [shape(path, line, location) for line in lines]
    runs = [sum(a for _, a in run) * k for run in shaped]
    margin = _MARGIN * size
    w = width or int(np.ceil(max(runs, default=0) + 2 * margin))
    h = int(np.ceil(2 * margin + _LEADING * size * len(lines)))
    surface = skia.Surface(max(w, 1), max(h, 1))
    canvas = surface.getCanvas()
    canvas.clear(skia.ColorWHITE)
    paint = skia.Paint(AntiAlias=True, Color=skia.ColorBLACK)
    ascender = font["hhea"].ascent * k
    cache: dict = {}
    for row, run in enumerate(shaped):
        x, y = margin, margin + ascender + row * _LEADING * size
        for name, advance in run:
            if name not in cache:
                cache[name] = glyph_path(font, name, location)
            canvas.save()
            canvas.translate(x, y)
            canvas.scale(k, -k)
            canvas.drawPath(cache[name], paint)
            canvas.restore()
            x += advance * k
    return bytes(surface.makeImageSnapshot().encodeToData())


def specimen_html(entries: Sequence[dict], title: str = "skeletal fonts") -> str:
    """An HTML page showing each ``{"family", "file", "text", "caption", "variations"?}``
    in its own ``@font-face`` (``file`` relative to the page)."""
    faces, blocks = [], []
    for i, e in enumerate(entries):
        family = f"skeletal-{i}"
        fmt = "opentype" if str(e["file"]).endswith(".otf") else "truetype"
        faces.append(f'@font-face {{ font-family: "{family}"; src: url("{html.escape(e["file"])}")'
                     f' format("{fmt}"); }}')
        settings = e.get("variations") or [None]
        rows = []
        for v in settings:
            style = "" if v is None else (' style="font-variation-settings: ' + ", ".join(
                f"'{t}' {x:g}" for t, x in v.items()) + '"')
            label = "" if v is None else " ".join(f"{t} {x:g}" for t, x in v.items())
            rows.append(f'<p class="sample" {style}>{html.escape(e["text"])}</p>'
                        + (f'<p class="axis">{html.escape(label)}</p>' if label else ""))
        blocks.append(f'<section><h2>{html.escape(e["family"])}</h2>'
                      f'<p class="caption">{html.escape(e.get("caption", ""))}</p>'
                      f'<div style="font-family: {family}">{"".join(rows)}</div></section>')
    css = ("body { font-family: sans-serif; margin: 2em; background: #fdfbf6; }"
           " .sample { font-size: 72px; margin: 0.2em 0; }"
           " .caption, .axis { color: #555; max-width: 60em; }")
    return (f"<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(title)}"
            f"</title>\n<style>\n{chr(10).join(faces)}\n{css}\n</style></head>\n<body>"
            f"<h1>{html.escape(title)}</h1>\n" + "\n".join(blocks) + "\n</body></html>\n")


def write_specimen(path: str | os.PathLike, font_path, lines, **kw) -> Path:
    """:func:`specimen_png` written atomically to ``path``."""
    write_atomic(path, specimen_png(font_path, lines, **kw))
    return Path(path)
