"""Font designs of the paper's Figs. 21-23, made from the gallery documents.

Run ``python examples/fonts/make_designs.py`` to rewrite the designs in this
folder. The gallery pages hold the figures' items in page units; here each
letter's applications are cut out, moved onto a baseline at y = 0 and scaled
to a 1000-unit em (application widths scale with their paths, the strokes'
definitions are kept as they are):

- ``roman.json``: the light design of Fig. 21 (k i l n o h m) with a Bold
  master whose stem, arch and hairline strokes are wider (a variable font).
- ``fig21_heavy.json``: the heavy design of Fig. 21, same strokes; the right
  leg of h applies "h-leg", defined in the glyph h only (an exception).
- ``fig22_shoes.json``: the light design with the definitions of Fig. 22
  ("stem" ending in a shoe, h's leg in a cursive exit).
- ``fig23_composite.json``: the components 禾 and 日 of Fig. 23 drawn once and
  placed in the glyphs 禾, 日 and 香 (and 香 in two more proportions as
  alternates), stroke weights unchanged by the placement.
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

HERE = Path(__file__).parent
GALLERY = HERE.parent / "gallery"
LETTERS = "kilnohm"
#: Rows of Fig. 21: baseline and ascender line (page units).
ROWS = {"heavy": (222.0, 90.0), "light": (488.0, 306.0)}
ASCENDER = 700.0
SIDE = 0.3  # side bearing beyond half a stem, in stem widths
BOLD = {"stem": 1.7, "h-leg": 1.7, "arch": 1.7, "hairline": 1.4}


def _numbers(d: str) -> list:
    return re.findall(r"[A-Za-z]|-?\d*\.?\d+(?:e-?\d+)?", d)


def transform_path(d, f):
    """Path data (M/L/C/A, absolute) or ``{"points"}`` mapped by the point map ``f``
    (a uniform scale and a translation, so arcs scale their radii)."""
    if isinstance(d, dict):
        return dict(d, points=[list(f(x, y)) for x, y in d["points"]])
    tokens, out, cmd, i = _numbers(d), [], None, 0
    scale = f(1, 0)[0] - f(0, 0)[0]
    while i < len(tokens):
        if tokens[i].isalpha():
            cmd = tokens[i]
            out.append(cmd)
            i += 1
            continue
        if cmd in "MLC":
            x, y = f(float(tokens[i]), float(tokens[i + 1]))
            out += [f"{x:.3f}", f"{y:.3f}"]
            i += 2
        elif cmd == "A":
            rx, ry, rot, large, sweep = tokens[i:i + 5]
            x, y = f(float(tokens[i + 5]), float(tokens[i + 6]))
            out += [f"{float(rx) * scale:.3f}", f"{float(ry) * scale:.3f}", rot, large, sweep,
                    f"{x:.3f}", f"{y:.3f}"]
            i += 7
        else:
            raise ValueError(f"unexpected path command {cmd!r}")
    return " ".join(out)


def _xs(item) -> list[float]:
    p = item["path"]
    if isinstance(p, dict):
        return [x for x, _ in p["points"]]
    toks = _numbers(p)
    xs, cmd, i = [], None, 0
    while i < len(toks):
        if toks[i].isalpha():
            cmd, i = toks[i], i + 1
        elif cmd == "A":
            xs.append(float(toks[i + 5]))
            i += 7
        else:
            xs.append(float(toks[i]))
            i += 2
    return xs


def letters(doc: dict, row: str) -> list[list[dict]]:
    """The row's applications, grouped into letters by gaps along x."""
    base, top = ROWS[row]
    apps = [it for it in doc["items"] if it["type"] == "application"]
    apps = [a for a in apps if top - 20 <= min(_ys(a)) and max(_ys(a)) <= base + 20]
    apps.sort(key=lambda a: min(_xs(a)))
    groups: list[list[dict]] = []
    right = -1e9
    for a in apps:
        if min(_xs(a)) > right + 12:
            groups.append([])
        groups[-1].append(a)
        right = max(right, max(_xs(a)))
    assert len(groups) == len(LETTERS), len(groups)
    return groups


def _ys(item) -> list[float]:
    p = item["path"]
    if isinstance(p, dict):
        return [y for _, y in p["points"]]
    toks = _numbers(p)
    ys, cmd, i = [], None, 0
    while i < len(toks):
        if toks[i].isalpha():
            cmd, i = toks[i], i + 1
        elif cmd == "A":
            ys.append(float(toks[i + 6]))
            i += 7
        else:
            ys.append(float(toks[i + 1]))
            i += 2
    return ys


def roman_glyphs(doc: dict, row: str) -> tuple[dict, float]:
    """Glyphs of one row of Fig. 21, and the scale from page to font units."""
    base, top = ROWS[row]
    s = ASCENDER / (base - top)
    glyphs = {}
    for name, group in zip(LETTERS, letters(doc, row), strict=True):
        stem = max(a["width"] for a in group) * s
        x0 = min(min(_xs(a)) for a in group)
        x1 = max(max(_xs(a)) for a in group)
        side = SIDE * stem + 0.5 * stem

        def f(x, y, x0=x0, side=side):
            return (round((x - x0) * s + side, 3), round((y - base) * s, 3))

        items = []
        for a in group:
            item = copy.deepcopy(a)
            item["path"] = transform_path(a["path"], f)
            item["width"] = round(a["width"] * s, 3)
            items.append(item)
        glyphs[name] = {"unicode": [ord(name)], "advance": round((x1 - x0) * s + 2 * side),
                        "items": items}
    glyphs["space"] = {"unicode": [32], "advance": 250}
    return glyphs, s


def _h_exception(glyphs: dict, strokes: dict) -> None:
    """The right leg of h applies "h-leg", defined in the glyph h only."""
    glyphs["h"]["strokes"] = {"h-leg": strokes.pop("h-leg")}


def info(family: str, xheight: float, style: str = "Regular") -> dict:
    return {"familyName": family, "styleName": style, "unitsPerEm": 1000,
            "ascender": 800, "descender": -200, "xHeight": round(xheight),
            "capHeight": round(ASCENDER), "versionMajor": 1, "versionMinor": 0,
            "copyright": "skeletal gallery designs (Figs. 21-23)"}


def bolder(definition: dict, factor: float) -> dict:
    """``definition`` with its flesh widened across the backbone by ``factor`` (points
    within the stroke's half thickness scale; points beyond it move out as much as
    the edge they sit on, so anchored serifs stay attached)."""
    out = copy.deepcopy(definition)
    half = 0.5 * definition["thickness"]

    def y(v):
        return v * factor if abs(v) <= half else v + (factor - 1) * half * (1 if v > 0 else -1)

    for item in out["flesh"]:
        if "points" in item:
            item["points"] = [[x, round(y(v), 4)] for x, v in item["points"]]
        elif "d" in item:
            toks = _numbers(item["d"])
            res, cmd, i = [], None, 0
            while i < len(toks):
                if toks[i].isalpha():
                    cmd = toks[i]
                    res.append(cmd)
                    i += 1
                else:
                    res += [toks[i], f"{y(float(toks[i + 1])):.4f}"]
                    i += 2
            item["d"] = " ".join(res)
    return out


def roman() -> dict:
    doc = json.loads((GALLERY / "fig21_roman_test_set.json").read_text())
    strokes = copy.deepcopy(doc["strokes"])
    glyphs, s = roman_glyphs(doc, "light")  # "h-leg" stays shared: the Bold master widens it
    bold = {name: bolder(strokes[name], k) for name, k in BOLD.items() if name in strokes}
    base, top = ROWS["light"]
    design = {"skeletal_font": 1, "info": info("Skeletal Roman", (base - 360) * s),
              "strokes": strokes, "glyphs": glyphs,
              "axes": {"wght": {"name": "Weight", "minimum": 400, "default": 400,
                                "maximum": 700}},
              "masters": {"Regular": {"location": {"wght": 400}},
                          "Bold": {"location": {"wght": 700}, "strokes": bold,
                                   "styleName": "Bold"}}}
    return design


def fig21_heavy() -> dict:
    doc = json.loads((GALLERY / "fig21_roman_test_set.json").read_text())
    strokes = copy.deepcopy(doc["strokes"])
    glyphs, s = roman_glyphs(doc, "heavy")
    _h_exception(glyphs, strokes)
    return {"skeletal_font": 1, "info": info("Skeletal Roman Heavy", (222 - 144) * s),
            "strokes": strokes, "glyphs": glyphs}


def fig22_shoes() -> dict:
    doc21 = json.loads((GALLERY / "fig21_roman_test_set.json").read_text())
    doc22 = json.loads((GALLERY / "fig22_shoes_and_exception.json").read_text())
    strokes = copy.deepcopy(doc22["strokes"])
    glyphs, s = roman_glyphs(doc21, "light")
    _h_exception(glyphs, strokes)
    return {"skeletal_font": 1, "info": info("Skeletal Roman Shoes", (488 - 360) * s),
            "strokes": strokes, "glyphs": glyphs}


#: Fig. 23: the first of its three characters; 禾 is its first five items, 日 the rest.
BOX = (120.0, -860.0, 880.0, -60.0)  # x0, y0, x1, y1 of a full-size component (font units)
WEIGHT = 2.5  # application widths: page units of Fig. 23 to font units


def fig23() -> dict:
    doc = json.loads((GALLERY / "fig23_composite_character.json").read_text())
    items = doc["items"][:9]
    parts = {"he": items[:5], "ri": items[5:]}
    components = {}
    for name, group in parts.items():
        pts = [p for a in group for p in a["path"]["points"]]
        x0, x1 = min(p[0] for p in pts), max(p[0] for p in pts)
        y0, y1 = min(p[1] for p in pts), max(p[1] for p in pts)
        s = min((BOX[2] - BOX[0]) / (x1 - x0), (BOX[3] - BOX[1]) / (y1 - y0)) * 0.9
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        mx, my = 0.5 * (BOX[0] + BOX[2]), 0.5 * (BOX[1] + BOX[3])

        def f(x, y, s=s, cx=cx, cy=cy, mx=mx, my=my):
            return (round(mx + (x - cx) * s, 3), round(my + (y - cy) * s, 3))

        comp = []
        for a in group:
            item = copy.deepcopy(a)
            item["path"] = transform_path(a["path"], f)
            item["width"] = round(a["width"] * WEIGHT, 3)  # one weight for both components
            comp.append(item)
        components[name] = {"items": comp}

    def place(name, top, bottom, left=BOX[0], right=BOX[2]):
        """Map the component's full box onto [left, right] × [top, bottom]."""
        sx = (right - left) / (BOX[2] - BOX[0])
        sy = (bottom - top) / (BOX[3] - BOX[1])
        return {"name": name, "scale": [round(sx, 5), round(sy, 5)],
                "offset": [round(left - BOX[0] * sx, 3), round(top - BOX[1] * sy, 3)]}

    def xiang(split, narrow=0.0):
        mid = BOX[1] + split * (BOX[3] - BOX[1])
        return [place("he", BOX[1], mid + 40), place("ri", mid + 40, BOX[3],
                                                      BOX[0] + 110 + narrow, BOX[2] - 110 - narrow)]

    glyphs = {
        "uni79BE": {"unicode": [0x79BE], "advance": 1000, "components": [place("he", *BOX[1::2])]},
        "uni65E5": {"unicode": [0x65E5], "advance": 1000,
                    "components": [place("ri", BOX[1], BOX[3], BOX[0] + 150, BOX[2] - 150)]},
        "uni9999": {"unicode": [0x9999], "advance": 1000, "components": xiang(0.52)},
        "uni9999.tall": {"advance": 1000, "components": xiang(0.62, 40)},
        "uni9999.short": {"advance": 1000, "components": xiang(0.42, -40)},
        "space": {"unicode": [32], "advance": 300},
    }
    info23 = info("Skeletal Composite", 500)
    info23.update({"ascender": 880, "descender": -120})
    return {"skeletal_font": 1, "info": info23, "strokes": doc["strokes"],
            "components": components, "glyphs": glyphs}


def main() -> None:
    for name, make in (("roman", roman), ("fig21_heavy", fig21_heavy),
                       ("fig22_shoes", fig22_shoes), ("fig23_composite", fig23)):
        text = json.dumps(make(), ensure_ascii=False, indent=1)
        (HERE / f"{name}.json").write_text(text + "\n", encoding="utf-8")
        print(HERE / f"{name}.json")


if __name__ == "__main__":
    main()
