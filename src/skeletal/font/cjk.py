"""A whole CJK font drawn with one set of brushes along the stroke medians of the
``hanzi-writer-data`` npm package (derived from Make Me a Hanzi; Arphic Public
Licence).

Each character file holds ``medians``: one polyline per brush stroke, in
writing order, in a 1024-unit em with y up and the baseline 124 units above
the em's bottom (so y runs from -124 to 900). Every median becomes one
application of a brush chosen by the stroke's length and its last direction:
short strokes get ``dot``, strokes that sweep down to the left or right get
``sweep`` (tapering to a point), the rest ``brush``. Run as
``skeletal font --hanzi DATA_DIR -o OUT.otf``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from skeletal.errors import InputError
from skeletal.io.files import read_input

UNITS_PER_EM = 1024
ASCENDER = 900
DESCENDER = -124
LICENCE_FILE = "ARPHICPL.TXT"
LICENCE_NOTE = ("Glyph skeletons from hanzi-writer-data (Make Me a Hanzi), derived from fonts "
                "by Arphic Technology; redistributable and modifiable under the Arphic Public "
                "License (ARPHICPL.TXT).")
LICENCE_URL = "https://raw.githubusercontent.com/chanind/hanzi-writer-data/master/ARPHICPL.TXT"
#: Brush width in font units, and the median lengths and turn that pick a brush.
WIDTH = 64
DOT_LENGTH = 140
#: A last direction this far below the horizontal (sine) sweeps out to a point.
SWEEP_DROP = 0.35


def _round_cap(cx: float, r: float, side: int, n: int = 9) -> list[list[float]]:
    """A half circle of radius ``r`` at ``(cx, 0)`` bulging towards ``side`` (±1 in x)."""
    a = np.linspace(-np.pi / 2, np.pi / 2, n)
    return [[round(cx + side * r * float(np.cos(t)), 3), round(r * float(np.sin(t)) * side, 3)]
            for t in a]


def brushes() -> dict:
    """The three brush definitions (backbone 100 long, thickness 10)."""
    def stroke(flesh, anchors):
        return {"backbone": [[0, 0], [100, 0]], "thickness": 10, "anchors": anchors,
                "flesh": flesh}

    ends = {"s": {"at": "start"}, "e": {"at": "end"}}
    # body: pressed at the start, slightly lighter at the end; round ends keep their shape
    brush = [{"type": "polygon", "points": [[0, -5.4], [30, -5], [100, -4.4], [100, 4.4],
                                            [30, 5], [0, 5.4]]},
             {"type": "polygon", "points": _round_cap(0, 5.4, -1), "anchor": "s"},
             {"type": "polygon", "points": _round_cap(100, 4.4, 1), "anchor": "e"}]
    sweep = [{"type": "polygon", "points": [[0, -5.4], [35, -4.8], [70, -3], [100, -0.3],
                                            [100, 0.3], [70, 3], [35, 4.8], [0, 5.4]]},
             {"type": "polygon", "points": _round_cap(0, 5.4, -1), "anchor": "s"}]
    dot = [{"type": "polygon", "points": [[0, -2.5], [60, -5.5], [100, -6], [100, 6], [60, 5.5],
                                          [0, 2.5]]},
           {"type": "polygon", "points": _round_cap(0, 2.5, -1), "anchor": "s"},
           {"type": "polygon", "points": _round_cap(100, 6, 1), "anchor": "e"}]
    return {"brush": stroke(brush, ends), "sweep": stroke(sweep, {"s": {"at": "start"}}),
            "dot": stroke(dot, ends)}


def choose_brush(median: np.ndarray) -> str:
    """``dot``, ``sweep`` or ``brush`` for a median in data units (y up): sweeps fall
    from start to end to the left or right."""
    length = float(np.hypot(*np.diff(median, axis=0).T).sum())
    if length < DOT_LENGTH:
        return "dot"
    d = median[-1] - median[0]
    n = float(np.hypot(*d))
    return "sweep" if n > 0 and -d[1] / n > SWEEP_DROP and abs(d[0]) / n > 0.3 else "brush"


def median_item(median) -> dict:
    """One application along a median (data units, y up) in design units (y down)."""
    pts = np.asarray(median, dtype=np.float64).reshape(-1, 2)
    pts = pts[np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]]
    if len(pts) < 2:
        pts = np.vstack([pts[:1], pts[:1] + [1.0, 0.0]])
    return {"type": "application", "stroke": choose_brush(pts),
            "path": {"points": [[float(x), float(-y)] for x, y in pts]},
            "width": WIDTH, "joint": "round"}


def read_characters(folder: str | os.PathLike, chars: str | None = None) -> dict[str, list]:
    """``{character: medians}`` from a ``hanzi-writer-data`` folder (one ``C.json`` each);
    ``chars`` limits it to those characters."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("expected the hanzi-writer-data folder (with one .json per "
                         "character)", str(folder))
    names = [folder / f"{c}.json" for c in chars] if chars else sorted(folder.glob("*.json"))
    out = {}
    for path in names:
        char = path.stem
        if len(char) != 1 or path.name == "package.json":
            continue
        raw = read_input(path, "JSON")
        try:
            data = json.loads(raw.decode("utf-8"))
            medians = data["medians"]
        except (ValueError, KeyError, TypeError) as e:
            raise InputError(f"expected character data with \"medians\" ({e})", str(path)) from None
        out[char] = medians
    if not out:
        raise InputError("found no character data", str(folder))
    return out


def cjk_design(characters: dict[str, list], family: str = "Skeletal Hanzi") -> dict:
    """A font design: one glyph ``uniXXXX`` per character, every median an application."""
    glyphs = {}
    for char, medians in characters.items():
        code = ord(char)
        name = f"uni{code:04X}" if code <= 0xFFFF else f"u{code:05X}"
        glyphs[name] = {"unicode": [code], "advance": UNITS_PER_EM,
                        "items": [median_item(m) for m in medians]}
    glyphs["space"] = {"unicode": [32], "advance": UNITS_PER_EM // 4}
    glyphs["uni3000"] = {"unicode": [0x3000], "advance": UNITS_PER_EM}
    info = {"familyName": family, "styleName": "Regular", "unitsPerEm": UNITS_PER_EM,
            "ascender": ASCENDER, "descender": DESCENDER, "xHeight": 500, "capHeight": 800,
            "openTypeNameLicense": LICENCE_NOTE, "openTypeNameLicenseURL": LICENCE_URL,
            "copyright": "Skeletons: Arphic Technology / Make Me a Hanzi (Arphic Public "
                         "License); brushes: skeletal"}
    return {"skeletal_font": 1, "info": info, "strokes": brushes(), "glyphs": glyphs}


def build_cjk(data: str | os.PathLike, output: str | os.PathLike, *, chars: str | None = None,
              workers: int | None = None, scheduler: str | None = None,
              design_out: str | os.PathLike | None = None) -> str:
    """Build the font of every character in ``data`` (a hanzi-writer-data folder) as
    ``output``, with the data's licence copied beside it; ``design_out`` also keeps
    the generated font design. Glyphs are built as :func:`skeletal.font.build`
    builds them (``workers``, ``scheduler``). Returns a one-line summary with the
    times taken."""
    from skeletal.font import build, parse_design
    from skeletal.io.atomic import write_atomic

    t0 = time.perf_counter()
    characters = read_characters(data, chars)
    design_json = cjk_design(characters)
    if design_out is not None:
        write_atomic(design_out, json.dumps(design_json, ensure_ascii=False).encode("utf-8"))
    design = parse_design(design_json, check_glyphs=False)  # the workers check the glyphs
    t1 = time.perf_counter()
    out = build(design, output, workers=workers, scheduler=scheduler)
    t2 = time.perf_counter()
    write_licence(data, Path(out).parent)
    where = (f"on {scheduler}" if scheduler else f"with {workers} Dask worker(s)" if workers
             else "in one process")
    return (f"{out}: {len(characters)} characters; design {t1 - t0:.1f} s, glyphs and "
            f"compilation {t2 - t1:.1f} s {where}")


def write_licence(data_dir: str | os.PathLike, folder: Path) -> Path:
    """Copy the data's Arphic Public Licence next to a font built from it."""
    src = Path(data_dir) / LICENCE_FILE
    dst = Path(folder) / LICENCE_FILE
    from skeletal.io.atomic import write_atomic

    write_atomic(dst, src.read_bytes())
    return dst
