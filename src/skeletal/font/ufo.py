"""UFO fonts (ufoLib2) from a design: info, glyph order, ``.notdef``, outlines."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import ufoLib2

from skeletal.font.design import FontDesign, GlyphSpec, Master
from skeletal.font.outline import Contour

NOTDEF = ".notdef"
#: ``.notdef`` box: advance and stem as fractions of the em.
_NOTDEF_ADVANCE = 0.5
_NOTDEF_STEM = 0.05


def new_ufo(design: FontDesign, master: Master | None = None) -> ufoLib2.Font:
    """An empty UFO carrying the design's info (the master's style name) and glyph order."""
    master = master or design.default
    font = ufoLib2.Font()
    for key, value in design.info.items():
        setattr(font.info, key, value)
    if len(design.masters) > 1 or master.name != "default":
        font.info.styleName = master.style_name
    names = [g.name for g in design.glyphs]
    font.lib["public.glyphOrder"] = names if NOTDEF in names else [NOTDEF] + names
    return font


def add_glyph(font: ufoLib2.Font, glyph: GlyphSpec, contours: Iterable[Contour]) -> None:
    """``glyph`` with its advance, code points and contours."""
    g = font.newGlyph(glyph.name)
    g.width = round(glyph.advance)
    g.unicodes = list(glyph.unicodes)
    pen = g.getPen()
    for c in contours:
        c.draw(pen)


def add_notdef(font: ufoLib2.Font) -> None:
    """A hollow box ``.notdef`` (unless the design draws its own)."""
    if NOTDEF in font:
        return
    info = font.info
    upm = info.unitsPerEm
    assert upm is not None  # every design sets unitsPerEm
    w, s = round(_NOTDEF_ADVANCE * upm), max(1, round(_NOTDEF_STEM * upm))
    top = round(info.capHeight or info.ascender or 0.7 * upm)
    g = font.newGlyph(NOTDEF)
    g.width = w
    pen = g.getPen()
    x0, x1 = s, w - s
    for (a, b, c, d), ccw in (((x0, 0, x1, top), True), ((x0 + s, s, x1 - s, top - s), False)):
        pts = [(a, b), (c, b), (c, d), (a, d)]
        pen.moveTo(pts[0])
        for q in (pts[1:] if ccw else pts[:0:-1]):
            pen.lineTo(q)
        pen.closePath()


def build_ufo(design: FontDesign, outlines: Callable[[GlyphSpec], Iterable[Contour]],
              master: Master | None = None) -> ufoLib2.Font:
    """A whole UFO: every glyph's ``outlines(glyph)`` plus ``.notdef``."""
    font = new_ufo(design, master)
    for glyph in design.glyphs:
        add_glyph(font, glyph, outlines(glyph))
    add_notdef(font)
    return font
