"""Text as outlines: runs of text shaped with HarfBuzz and drawn with fontTools pens.

The font is the one the system gives for the requested family, weight and
style (``fc-match``); when the system has no font of that family (or no
fontconfig), the bundled DejaVu Sans subset (``skeletal/fonts``, its licence
beside it) is used and the caller is told of the substitution. Generic
families (``sans-serif``, ``serif``, ``monospace``, …) are whatever the
system maps them to, and count as found.

Outlines are exact: TrueType quadratics become cubics by degree elevation,
CFF cubics stay as they are; coordinates are in user units, y down, the
baseline through the run's origin.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np
import uharfbuzz as hb
from fontTools.pens.basePen import BasePen
from fontTools.ttLib import TTFont

from skeletal.geometry.path import CUBIC, LINE, Subpath, line_ctrl
from skeletal.io.files import read_input

BUNDLED_FAMILY = "DejaVu Sans"
GENERIC = {"serif", "sans-serif", "monospace", "cursive", "fantasy", "system-ui"}
#: Seconds ``fc-match`` may take before the bundled font is used.
_FC_TIMEOUT = 5.0


@dataclass(frozen=True)
class FontChoice:
    """The font file for a request; ``substituted`` when it is not the family asked for."""

    path: str
    family: str
    substituted: bool


def bundled_font() -> str:
    return str(resources.files("skeletal") / "fonts" / "DejaVuSans.ttf")


def _families(text: str) -> list[str]:
    return [f.strip().strip("'\"").strip() for f in text.split(",") if f.strip()]


@lru_cache(maxsize=64)
def choose_font(family: str, weight: int = 400, italic: bool = False) -> FontChoice:
    """The font for a CSS ``font-family`` list, ``font-weight`` and italic style."""
    families = _families(family) or ["sans-serif"]
    fc = shutil.which("fc-match")
    if fc is not None:
        for name in families:
            found = _fc_match(fc, name, weight, italic)
            if found is None:
                continue
            path, got = found
            if name.lower() in GENERIC or got.lower() == name.lower():
                return FontChoice(path, got, False)
    return FontChoice(bundled_font(), BUNDLED_FAMILY, families[0].lower() != "dejavu sans")


def _fc_match(fc: str, name: str, weight: int, italic: bool) -> tuple[str, str] | None:
    # fontconfig weights: 80 regular, 200 bold (CSS 400/700), roughly linear between
    fc_weight = int(max(0, min(210, 80 + (weight - 400) * 120 / 300)))
    pattern = f"{name}:weight={fc_weight}" + (":slant=100" if italic else "")
    try:
        done = subprocess.run([fc, pattern, "--format", "%{file}\n%{family[0]}"],
                              capture_output=True, text=True, timeout=_FC_TIMEOUT, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    lines = done.stdout.splitlines()
    if done.returncode != 0 or len(lines) < 2 or not Path(lines[0]).is_file():
        return None
    if not lines[0].lower().endswith((".ttf", ".otf")) or not _readable(lines[0]):
        return None
    return lines[0], lines[1]


def _readable(path: str) -> bool:
    """Whether fontTools can read the font's header, character map and outlines."""
    try:
        font, _, _ = _font(path)
        font["head"]
        font.getBestCmap()
        font.getGlyphSet()
    except Exception:  # noqa: BLE001 - any failure of a system font means: use another
        return False
    return True


class _SubpathPen(BasePen):
    """A fontTools pen collecting contours as subpaths (font units, y up)."""

    def __init__(self, glyphset=None):
        super().__init__(glyphset)
        self.subpaths: list[Subpath] = []
        self._start = None
        self._kinds: list[int] = []
        self._ctrl: list[np.ndarray] = []

    def _moveTo(self, p):
        self._start = np.array(p, dtype=np.float64)
        self._kinds, self._ctrl = [], []

    def _lineTo(self, p):
        cur = self._cur()
        self._kinds.append(LINE)
        self._ctrl.append(line_ctrl(cur[None], np.array(p, dtype=np.float64)[None])[0])

    def _curveToOne(self, p1, p2, p3):
        self._kinds.append(CUBIC)
        self._ctrl.append(np.array([p1, p2, p3], dtype=np.float64))

    def _qCurveToOne(self, p1, p2):
        p0, q, p = self._cur(), np.array(p1, np.float64), np.array(p2, np.float64)
        self._curveToOne(p0 + 2 / 3 * (q - p0), p + 2 / 3 * (q - p), p)

    def _cur(self) -> np.ndarray:
        cur = self._ctrl[-1][2] if self._ctrl else self._start
        assert cur is not None  # pens draw inside a contour
        return cur

    def _closePath(self):
        if self._start is not None and self._kinds:
            if not np.array_equal(self._cur(), self._start):
                self._lineTo(tuple(self._start))
            self.subpaths.append(Subpath(self._start, np.array(self._kinds, np.int8),
                                         np.array(self._ctrl, np.float64), True))
        self._start = None

    _endPath = _closePath


@lru_cache(maxsize=16)
def _font(path: str):
    data = read_input(path, "font")
    return TTFont(io.BytesIO(data), lazy=True), hb.Font(hb.Face(data)), data


def text_run(text: str, font_path: str, size: float, x: float, y: float,
             letter_spacing: float = 0.0) -> tuple[list[Subpath], float]:
    """Outlines of ``text`` at ``size`` user units with its origin at ``(x, y)``
    (left end of the baseline), and the run's advance (user units)."""
    tt, font, _ = _font(font_path)
    upem = tt["head"].unitsPerEm
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, {"kern": True, "liga": True})
    glyphset = tt.getGlyphSet()
    order = tt.getGlyphOrder()
    scale = size / upem
    out: list[Subpath] = []
    pen_x = 0.0
    for info, pos in zip(buf.glyph_infos, buf.glyph_positions, strict=True):
        name = order[info.codepoint] if info.codepoint < len(order) else ".notdef"
        pen = _SubpathPen(glyphset)
        glyphset[name].draw(pen)
        ox, oy = pen_x + pos.x_offset, pos.y_offset
        m = np.array([[scale, 0.0, x + ox * scale], [0.0, -scale, y - oy * scale]])
        out.extend(sp.transformed(m) for sp in pen.subpaths)
        pen_x += pos.x_advance + letter_spacing / scale
    return out, pen_x * scale
