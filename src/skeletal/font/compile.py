"""Font files from a design: UFO (ufoLib2), OTF/TTF (ufo2ft) and variable TTF
(a designspace compiled by ufo2ft with fontTools.varLib).

Static fonts: overlaps removed, cubic CFF outlines for OTF; quadratic TrueType
outlines for TTF, converted (cu2qu) before they are put on the integer grid
(:mod:`skeletal.font.outline`); ufo2ft reverses them to the TrueType direction.
Variable fonts keep the overlapping line contours of every master and flag them with the TrueType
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
from skeletal.font.designspace import design_space, master_filename
from skeletal.font.glyphs import TOLERANCE, GlyphJob, map_glyphs, static_glyphs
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
               quadratic: bool = False, workers: int | None = None,
               scheduler: str | None = None):
    """The UFO of one master (default: the default master) with overlap-free outlines
    (TrueType quadratic splines if ``quadratic``), its glyphs built serially or on
    Dask (:func:`~skeletal.font.glyphs.map_glyphs`)."""
    master = master or design.default
    contours = static_glyphs(design, master, tolerance=tolerance, quadratic=quadratic,
                             workers=workers, scheduler=scheduler)
    return build_ufo(design, lambda g: contours[g.name], master)


def master_ufos(design: FontDesign, *, tolerance: float = TOLERANCE,
                workers: int | None = None, scheduler: str | None = None) -> list:
    """One UFO per master with interpolation-compatible (overlapping) outlines."""
    per_glyph = map_glyphs(design, GlyphJob(None, tolerance), workers=workers,
                           scheduler=scheduler)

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
    """A variable TTF from the masters' UFOs (``ufos`` in the order of ``design.masters``),
    with a named instance at every master. Every point keeps its deltas (no IUP
    optimisation of ``gvar``, which would let instances at the masters stray by up
    to half a unit), so those instances equal the masters exactly."""
    import ufo2ft

    font = ufo2ft.compileVariableTTF(design_space(design, ufos), optimizeGvar=False,
                                     cubicConversionError=CU2QU_ERROR)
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
          tolerance: float = TOLERANCE, workers: int | None = None,
          scheduler: str | None = None) -> Path:
    """Write the design as ``output`` (``.ufo`` folder, ``.otf`` or ``.ttf``).

    ``variable`` builds a variable TTF (or, for ``.ufo``, one UFO per master next to
    ``output``, named ``STEM-MASTER.ufo``, and ``STEM.designspace`` that fontmake
    builds; the returned path is then the .designspace). Files are
    written atomically; a failed build leaves none. Glyphs are built on a local
    Dask cluster of ``workers`` processes or on the cluster of ``scheduler`` when
    given (the same font as serially), else in this process.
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
        if variable:
            return write_masters(design, master_ufos(design, tolerance=tolerance,
                                                     workers=workers, scheduler=scheduler), out)
        write_ufo(static_ufo(design, tolerance=tolerance, workers=workers,
                             scheduler=scheduler), out)
        return out
    if variable:
        font = compile_variable(design, master_ufos(design, tolerance=tolerance,
                                                    workers=workers, scheduler=scheduler))
    else:
        ufo = static_ufo(design, tolerance=tolerance, quadratic=fmt == ".ttf",
                         workers=workers, scheduler=scheduler)
        font = compile_static(ufo, fmt)
    write_atomic(out, font_bytes(font))
    return out


def write_masters(design: FontDesign, ufos: list, out: Path) -> Path:
    """The master UFOs beside ``out`` (``STEM-MASTER.ufo``) and ``STEM.designspace``
    naming them by relative path; the design space is written last."""
    names = [master_filename(out.stem, m.name) for m in design.masters]
    for ufo, name in zip(ufos, names, strict=True):
        write_ufo(ufo, out.with_name(name))
    path = out.with_suffix(".designspace")
    doc = design_space(design, filenames=names)
    write_atomic(path, doc.tostring(encoding="utf-8"))
    return path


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
