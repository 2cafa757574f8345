"""Fonts from skeletal designs (DESIGN §6): one set of strokes draws every glyph.

``load_design`` checks a font design; ``build`` writes it as UFO, OTF, TTF or a
variable TTF. Glyph outlines are the engine's own renderings of each glyph's
applications (see :mod:`skeletal.font.glyphs`).
"""

from __future__ import annotations

import os
from pathlib import Path

from skeletal.api import read_json
from skeletal.errors import InputError
from skeletal.font.compile import build
from skeletal.font.design import FontDesign, parse_design

__all__ = ["FontDesign", "build", "load_design", "parse_design"]


def load_design(source, *, check_glyphs: bool = True) -> FontDesign:
    """A checked :class:`FontDesign` from a file name or a parsed dict; relative file
    names inside it (SVG stroke definitions) are read from the file's folder.
    ``check_glyphs=False`` defers checking glyph items to their first drawing."""
    if isinstance(source, dict):
        return parse_design(source, check_glyphs=check_glyphs)
    if not isinstance(source, str | os.PathLike):
        raise InputError(f"expected a file name or a dict, got {type(source).__name__}",
                         "load_design")
    path = Path(source)
    return parse_design(read_json(path), base_dir=path.parent, source=str(path),
                        check_glyphs=check_glyphs)
