"""The palette: every document stroke and library stroke, with thumbnails.

A thumbnail is the stroke applied along one gentle S curve
(``THUMB_PATH``, 200 × 60 page units) at a width keeping the definition's
aspect ratio within ``[8, 40]``, written by the SVG writer as straight
segments within ``THUMB_TOLERANCE`` (about a pixel of the palette). Thumbnails are
cached by the engine's key of the stroke's definitions.
"""

from __future__ import annotations

from skeletal import library
from skeletal.api import Application, apply, render_bytes
from skeletal.editor.engine import Engine
from skeletal.geometry.path_input import to_subpath
from skeletal.io.items import LIBRARY_PREFIX

THUMB_PATH = "M 10 40 C 60 5 120 75 190 30"
THUMB_LENGTH = 190.0
THUMB_WIDTH = (8.0, 40.0)
THUMB_TOLERANCE = 1.0


def entries(strokes: dict) -> list[dict]:
    """``[{"name", "title", "library"}]``: document strokes, then library strokes."""
    out = [{"name": n, "title": n, "library": False} for n in strokes]
    out += [{"name": LIBRARY_PREFIX + n, "title": library.title(n), "library": True,
             "description": library.describe(n)} for n in library.names()]
    return out


class Thumbnails:
    """SVG thumbnails of strokes, cached by their definitions."""

    def __init__(self, engine: Engine):
        self.engine = engine
        self._cache: dict[str, bytes] = {}

    def svg(self, name: str, strokes: dict) -> bytes:
        """The thumbnail of stroke ``name``; raises ``SkeletalError`` for a broken one."""
        deps = {} if name.startswith(LIBRARY_PREFIX) else self.engine.dependencies([name], strokes)
        key = name + "\n" + self.engine.definitions_key(deps)
        if key not in self._cache:
            stroke = self.engine.stroke(name, strokes, "stroke")
            b = stroke.backbone_length
            width = min(max(stroke.thickness * THUMB_LENGTH / b, THUMB_WIDTH[0]), THUMB_WIDTH[1])
            picture = apply(Application(stroke, to_subpath(THUMB_PATH), width=width,
                                        tolerance=THUMB_TOLERANCE))
            self._cache[key] = render_bytes(picture, ".svg", tolerance=THUMB_TOLERANCE, fit=False)
        return self._cache[key]
