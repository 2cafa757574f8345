"""Font files from a design: UFO (ufoLib2), OTF/TTF (ufo2ft) and variable TTF
(a designspace compiled by ufo2ft with fontTools.varLib).

Static fonts: overlaps removed, cubic CFF outlines for OTF; ufo2ft converts them
to quadratic TrueType outlines for TTF (cu2qu, within ``CU2QU_ERROR`` em,
directions reversed to the TrueType convention). Variable fonts keep the
overlapping line contours of every master and flag them with the TrueType
overlap bit, so that rasterisers fill them by the nonzero rule.
"""

from __future__ import annotations

import io
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from fontTools.ttLib import TTFont

from skeletal.errors import InputError
from skeletal.font.design import FontDesign, GlyphSpec, Master
from skeletal.font.glyphs import TOLERANCE, interpolatable_glyph, static_glyphs
from skeletal.font.outline import Contour
from skeletal.font.ufo import build_ufo
from skeletal.io.atomic import write_atomic

FORMATS = (".ufo", ".otf", ".ttf")
#: Largest cubic-to-quadratic error, as a fraction of the em (ufo2ft's default).
CU2QU_ERROR = 0.001
#: glyf flags: OVERLAP_SIMPLE (first point's flag) and OVERLAP_COMPOUND (component flag).
_OVERLAP_SIMPLE = 0x40
_OVERLAP_COMPOUND = 0x0400


def static_ufo(design: FontDesign, master=None, *, tolerance: float = TOLERANCE,
               workers: int = 1):
    """The UFO of one master (default: the default master) with overlap-free outlines,
    its glyphs built in ``workers`` processes."""
    master = master or design.default
    contours = static_glyphs(design, master, tolerance=tolerance, workers=workers)
    return build_ufo(design, lambda g: contours[g.name], master)


def master_ufos(design: FontDesign, *, tolerance: float = TOLERANCE) -> list:
    """One UFO per master with interpolation-compatible (overlapping) outlines."""
    per_glyph = {g.name: interpolatable_glyph(design, g, tolerance=tolerance)
                 for g in design.glyphs}
    def outlines_of(m: Master) -> Callable[[GlyphSpec], list[Contour]]:
        return lambda g: per_glyph[g.name][m.name]

    return [build_ufo(design, outlines_of(m), m) for m in design.masters]


def compile_static(ufo, fmt: str) -> TTFont:
    """An OTF (CFF) or TTF font from a UFO through ufo2ft."""
    import ufo2ft

    if fmt == ".otf":
        return ufo2ft.compileOTF(ufo, removeOverlaps=False, optimizeCFF=ufo2ft.CFFOptimization.NONE)
    return ufo2ft.compileTTF(ufo, removeOverlaps=False, cubicConversionError=CU2QU_ERROR)


def compile_variable(design: FontDesign, ufos: list) -> TTFont:
    """A variable TTF from the masters' UFOs (``ufos`` in the order of ``design.masters``)."""
    import ufo2ft
    from fontTools.designspaceLib import AxisDescriptor, DesignSpaceDocument, SourceDescriptor

    doc = DesignSpaceDocument()
    for a in design.axes:
        axis = AxisDescriptor()
        axis.tag, axis.name = a.tag, a.name
        axis.minimum, axis.default, axis.maximum = a.minimum, a.default, a.maximum
        doc.addAxis(axis)
    for m, ufo in zip(design.masters, ufos, strict=True):
        src = SourceDescriptor()
        src.font, src.name, src.styleName = ufo, m.name, m.style_name
        src.familyName = design.info["familyName"]
        src.location = {a.name: m.location[a.tag] for a in design.axes}
        doc.addSource(src)
    font = ufo2ft.compileVariableTTF(doc, cubicConversionError=CU2QU_ERROR)
    set_overlap_flags(font)
    return font


def set_overlap_flags(font: TTFont) -> None:
    """Mark every glyph as possibly overlapping (TrueType OVERLAP_SIMPLE/COMPOUND)."""
    glyf = font["glyf"]
    for name in font.getGlyphOrder():
        g = glyf[name]
        if g.isComposite():
            g.components[0].flags |= _OVERLAP_COMPOUND
        elif g.numberOfContours > 0:
            g.flags[0] |= _OVERLAP_SIMPLE


def font_bytes(font: TTFont) -> bytes:
    buf = io.BytesIO()
    font.save(buf)
    return buf.getvalue()


def build(design: FontDesign, output: str | os.PathLike, *, variable: bool = False,
          tolerance: float = TOLERANCE, workers: int = 1) -> Path:
    """Write the design as ``output`` (``.ufo`` folder, ``.otf`` or ``.ttf``).

    ``variable`` builds a variable TTF (or, for ``.ufo``, one UFO per master next to
    ``output``, named ``STEM-MASTER.ufo``). Files are
    written atomically; a failed build leaves none. Static glyphs are built in
    ``workers`` processes.
    """
    out = Path(output)
    fmt = out.suffix.lower()
    if fmt not in FORMATS:
        raise InputError(f"expected an output name ending in {', '.join(FORMATS)}, got "
                         f"{fmt or 'no extension'}", "output")
    if variable and fmt == ".otf":
        raise InputError("variable fonts are written as .ttf (or .ufo masters)", "--variable")
    if variable and len(design.masters) < 2:
        raise InputError("expected at least two masters for a variable font", "--variable")
    if fmt == ".ufo":
        ufos = master_ufos(design, tolerance=tolerance) if variable else [
            static_ufo(design, tolerance=tolerance, workers=workers)]
        names = [out] if not variable else [out.with_name(f"{out.stem}-{m.name}.ufo")
                                            for m in design.masters]
        for ufo, name in zip(ufos, names, strict=True):
            write_ufo(ufo, name)
        return out
    if variable:
        font = compile_variable(design, master_ufos(design, tolerance=tolerance))
    else:
        font = compile_static(static_ufo(design, tolerance=tolerance, workers=workers), fmt)
    write_atomic(out, font_bytes(font))
    return out


def write_ufo(ufo, path: Path) -> None:
    """Save a UFO folder whole: written beside ``path`` and moved into place."""
    path = Path(path)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        ufo.save(tmp / path.name)
        if path.exists():
            shutil.rmtree(path)
        os.replace(tmp / path.name, path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
