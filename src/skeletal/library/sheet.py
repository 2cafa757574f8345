"""A preview sheet of the built-in strokes: each applied along one test S-curve, labelled.

Labels are drawn with a small single-line font of this module (lower-case
letters, digits, ``-``, ``_``, ``.`` and space) as stroked polylines, so the
sheet is an ordinary Picture: it saves to SVG, PNG, PDF or geometry JSON
alike and needs no system fonts.
"""

from __future__ import annotations

import numpy as np

from skeletal import library
from skeletal.deform.apply import apply
from skeletal.geometry.path import Subpath
from skeletal.geometry.path_input import to_subpath
from skeletal.model.application import Application
from skeletal.model.drawing import shapes_picture
from skeletal.model.picture import Picture
from skeletal.model.shapes import PathShape
from skeletal.model.style import Style
from skeletal.recursive import evaluation

#: The test path of one cell (cell coordinates): an S-curve, 300 × 170 cell.
S_CURVE = "M 28 112 C 100 8 180 176 272 58"
CELL = (300.0, 170.0)
WIDTH = 30.0
LABEL_HEIGHT = 13.0
INK = "#222222"

# Glyphs on a grid 4 wide: ascender 0, x-height 3, baseline 7, descender 9.
# Polylines are separated by ";", points by spaces.
_GLYPHS = {
    "a": "4,3 4,7;4,4 3,3 1,3 0,4 0,6 1,7 3,7 4,6",
    "b": "0,0 0,7;0,4 1,3 3,3 4,4 4,6 3,7 1,7 0,6",
    "c": "4,4 3,3 1,3 0,4 0,6 1,7 3,7 4,6",
    "d": "4,0 4,7;4,4 3,3 1,3 0,4 0,6 1,7 3,7 4,6",
    "e": "0,5 4,5 4,4 3,3 1,3 0,4 0,6 1,7 3,7 4,6.4",
    "f": "3.6,0.4 3,0 2.2,0 1.4,0.8 1.4,7;0,3 3,3",
    "g": "4,3 4,8 3,9 1,9 0.2,8.4;4,4 3,3 1,3 0,4 0,6 1,7 3,7 4,6",
    "h": "0,0 0,7;0,4 1,3 3,3 4,4 4,7",
    "i": "2,3 2,7;2,1.1 2,1.5",
    "j": "3,3 3,8 2,9 1,9 0.4,8.6;3,1.1 3,1.5",
    "k": "0,0 0,7;3.6,3 0,5.6;1.4,4.6 4,7",
    "l": "1.6,0 1.6,6 2.4,7 3,7",
    "m": "0,3 0,7;0,4 0.8,3 1.4,3 2,4 2,7;2,4 2.6,3 3.2,3 4,4 4,7",
    "n": "0,3 0,7;0,4 1,3 3,3 4,4 4,7",
    "o": "1,3 3,3 4,4 4,6 3,7 1,7 0,6 0,4 1,3",
    "p": "0,3 0,9;0,4 1,3 3,3 4,4 4,6 3,7 1,7 0,6",
    "q": "4,3 4,9;4,4 3,3 1,3 0,4 0,6 1,7 3,7 4,6",
    "r": "0.4,3 0.4,7;0.4,4.6 1.8,3.2 2.6,3 3.6,3.2",
    "s": "3.8,3.6 3.2,3 0.8,3 0.2,3.6 0.2,4.4 0.8,5 3.2,5 3.8,5.6 3.8,6.4 3.2,7 0.8,7 0.2,6.4",
    "t": "1.4,1 1.4,6.2 2.2,7 3.4,7;0,3 3.2,3",
    "u": "0,3 0,6 1,7 3,7 4,6;4,3 4,7",
    "v": "0,3 2,7 4,3",
    "w": "0,3 1,7 2,4.4 3,7 4,3",
    "x": "0,3 4,7;4,3 0,7",
    "y": "0,3 2,7;4,3 1.2,9",
    "z": "0,3 4,3 0,7 4,7",
    "0": "1,0 3,0 4,1 4,6 3,7 1,7 0,6 0,1 1,0",
    "1": "1,1.2 2.2,0 2.2,7",
    "2": "0,1 1,0 3,0 4,1 4,2.6 0,7 4,7",
    "3": "0,0.6 1,0 3,0 4,1 4,2.4 3,3.4 1.6,3.4;3,3.4 4,4.4 4,6 3,7 1,7 0,6.4",
    "4": "3,7 3,0 0,5 4,5",
    "5": "4,0 0.4,0 0,3.2 3,3 4,4 4,6 3,7 1,7 0,6.4",
    "6": "3.6,0.4 2.6,0 1.4,0 0,1.6 0,6 1,7 3,7 4,6 4,4.4 3,3.4 1,3.4 0,4.4",
    "7": "0,0 4,0 1.4,7",
    "8": "1,3.4 0.2,2.6 0.2,0.8 1,0 3,0 3.8,0.8 3.8,2.6 3,3.4 1,3.4 0,4.4 0,6 1,7 3,7 4,6 4,4.4"
         " 3,3.4",
    "9": "4,2.6 3,3.6 1,3.6 0,2.6 0,1 1,0 3,0 4,1 4,5.4 2.6,7 1.4,7 0.4,6.6",
    "-": "0.6,5 3.4,5",
    "_": "0,8 4,8",
    ".": "1.8,6.6 1.8,7",
}
_ADVANCE = 5.6


def text_shape(text: str, x: float, y: float, height: float = LABEL_HEIGHT,
               colour: str = INK) -> PathShape | None:
    """``text`` in the sheet's line font, baseline-left at ``(x, y)``; ascender to
    descender spans ``height``. Characters it lacks are drawn as spaces."""
    s = height / 9.0
    subpaths = []
    for i, ch in enumerate(text.lower()):
        glyph = _GLYPHS.get(ch)
        if not glyph:
            continue
        for run in glyph.split(";"):
            pts = np.array([[float(v) for v in p.split(",")] for p in run.split()])
            pts = pts * s + (x + i * _ADVANCE * s, y - 7.0 * s)
            subpaths.append(Subpath.polyline(pts))
    if not subpaths:
        return None
    style = Style(fill=None, stroke=colour, stroke_width=0.9 * s, stroke_linejoin="round",
                  stroke_linecap="round")
    return PathShape(tuple(subpaths), style)


def text_width(text: str, height: float = LABEL_HEIGHT) -> float:
    return (len(text) * _ADVANCE - (_ADVANCE - 4.0)) * height / 9.0 if text else 0.0


def sheet(names=None, *, columns: int = 3, tolerance: float = 0.1) -> tuple[Picture, dict]:
    """Every stroke of ``names`` (default: the whole library) applied along
    :data:`S_CURVE`, its full lateral extent :data:`WIDTH` wide on the page,
    with its name under it; and the canvas ``{"width", "height",
    "background"}`` that holds them. ``tolerance`` is in page units."""
    names = library.names() if names is None else list(names)
    cw, ch = CELL
    rows = max(1, -(-len(names) // columns))
    parts = []
    ev = evaluation()
    for k, name in enumerate(names):
        ox, oy = (k % columns) * cw, (k // columns) * ch
        stroke = library.load(name)
        width = WIDTH * stroke.thickness / _extent(stroke)
        app = Application(stroke, to_subpath(S_CURVE), width=width, tolerance=tolerance)
        parts.append(apply(app, ev).transformed([[1.0, 0.0, ox], [0.0, 1.0, oy]]))
        label = text_shape(name, ox + (cw - text_width(name)) / 2, oy + ch - 8.0)
        if label is not None:
            parts.append(shapes_picture([label], tolerance))
    canvas = {"width": columns * cw, "height": rows * ch, "background": "#ffffff"}
    return Picture.concat(parts), canvas


def _extent(stroke) -> float:
    """The flesh's full lateral extent (definition units)."""
    pic = stroke.flesh(1e-3 * stroke.backbone_length)
    _, py = stroke.local(pic.coords)
    extent = float(py.max() - py.min()) if len(py) else 0.0
    return extent if extent > 0 else stroke.thickness
