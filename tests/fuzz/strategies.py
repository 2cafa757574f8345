"""Hypothesis strategies that build documents (DESIGN §3.1) and SVG stroke definitions
(DESIGN §3.2) from the schema, with numbers drawn mostly from drawing-sized ranges and
sometimes from :data:`~tests.fuzz.mutate.HOSTILE_NUMBERS`."""

from __future__ import annotations

from hypothesis import strategies as st

from tests.fuzz.mutate import EXAMPLES, HOSTILE_NUMBERS, NON_FINITE

ordinary = st.floats(-500, 500, allow_nan=False, allow_infinity=False)
sizes = st.floats(0.1, 200, allow_nan=False, allow_infinity=False)
hostile = st.sampled_from(HOSTILE_NUMBERS)


def numbers(base=ordinary):
    """Mostly ``base``, sometimes a hostile number."""
    return st.one_of(base, base, base, base, hostile)


coord = numbers()
size = numbers(sizes)
point = st.lists(coord, min_size=2, max_size=2)
points = st.lists(point, min_size=1, max_size=8)
colours = st.sampled_from(["#204060", "red", "none", "rgba(0,0,0,0.5)", "#zz", "hsl(10,50%,50%)"])


@st.composite
def path_data(draw):
    cmds = [f"M {draw(coord):g} {draw(coord):g}"]
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from("LCQAZ"))
        if kind == "L":
            cmds.append(f"L {draw(coord):g} {draw(coord):g}")
        elif kind == "C":
            cmds.append("C " + " ".join(f"{draw(coord):g}" for _ in range(6)))
        elif kind == "Q":
            cmds.append("Q " + " ".join(f"{draw(coord):g}" for _ in range(4)))
        elif kind == "A":
            cmds.append(f"A {draw(size):g} {draw(size):g} {draw(coord):g} 0 1 "
                        f"{draw(coord):g} {draw(coord):g}")
        else:
            cmds.append("Z")
    return " ".join(cmds)


def style(closed: bool):
    return st.fixed_dictionaries({}, optional={
        "fill": colours, "stroke": colours, "stroke_width": size,
        "opacity": st.one_of(st.floats(0, 1), hostile),
        "fill_rule": st.sampled_from(["nonzero", "evenodd", "odd"]),
        "stroke_mode": st.sampled_from(["outline", "hairline"]),
    })


@st.composite
def shape(draw, image_ok: bool = True):
    kind = draw(st.sampled_from(["polygon", "polyline", "path", "points"]
                                + (["image"] if image_ok else [])))
    item = {"type": kind}
    if kind in ("polygon", "polyline"):
        item["points"] = draw(st.lists(point, min_size=2 if kind == "polyline" else 3,
                                       max_size=8))
    elif kind == "path":
        item["d"] = draw(path_data())
    elif kind == "points":
        item["points"] = draw(points)
        item["radius"] = draw(size)
    else:
        item.update(href=str(EXAMPLES / "image_flesh.png"), x=draw(coord), y=draw(coord),
                    width=draw(size), height=draw(size))
    item.update(draw(style(kind != "polyline")))
    return item


@st.composite
def application(draw, strokes: list[str]):
    item = {"type": "application", "stroke": draw(st.sampled_from(strokes + ["library:rope"])),
            "path": draw(st.one_of(path_data(),
                                   st.fixed_dictionaries({"points": st.lists(point, min_size=2,
                                                                             max_size=6)},
                                                         optional={"smooth": st.booleans()})))}
    item.update(draw(st.fixed_dictionaries({}, optional={
        "width": numbers(st.floats(-60, 60).filter(lambda w: abs(w) > 0.5)),
        "shear": numbers(st.floats(-60, 60)),
        "style": st.sampled_from(["sausage", "ribbon"]),
        "joint": st.sampled_from(["mitre", "bevel", "round"]),
        "mitre_limit": numbers(st.floats(1, 10)),
        "tolerance": numbers(st.floats(0.01, 1)),
        "width_profile": st.just([[0, 0.3], [0.5, 1], [1, 0.2]]),
        "reference_points": st.sampled_from([[[0.5, 0.3]], [[0.2, 0.4], [0.6, 0.7]]]),
    })))
    return item


@st.composite
def definition(draw, name: str, names: list[str]):
    flesh = draw(st.lists(shape(), min_size=1, max_size=3))
    recursion = draw(st.sampled_from([None, {"mode": "ifs", "points": 2000},
                                      {"mode": "expand", "depth": 3}]))
    if recursion is not None:
        bb = 100.0
        flesh.append({"type": "application", "stroke": name,
                      "path": f"M 0 0 L {draw(st.floats(20, 60)):g} {draw(st.floats(-30, 30)):g}",
                      "width": draw(st.floats(5, 40))})
        flesh.append({"type": "application", "stroke": name,
                      "path": f"M {bb / 2:g} 0 L {bb:g} {draw(st.floats(-30, 30)):g}",
                      "width": draw(st.floats(5, 40))})
    elif names and draw(st.booleans()):
        flesh.append(draw(application(names)))
    d = {"backbone": draw(st.one_of(st.just([[0, 0], [100, 0]]),
                                    st.lists(point, min_size=2, max_size=2))),
         "flesh": flesh}
    if draw(st.booleans()):
        d["thickness"] = draw(size)
    if recursion is not None:
        d["recursion"] = recursion
    if draw(st.integers(0, 3)) == 0:
        d["anchors"] = {"a": {"at": draw(st.sampled_from(["start", "end", "middle", 0.3]))}}
        d["flesh"][0]["anchor"] = "a"
    return d


@st.composite
def documents(draw):
    """A whole document: canvas, up to three strokes, up to four items."""
    names = [f"s{i}" for i in range(draw(st.integers(1, 3)))]
    strokes = {}
    for i, name in enumerate(names):
        strokes[name] = draw(definition(name, names[:i]))
    items = draw(st.lists(st.one_of(application(names), shape()), min_size=1, max_size=4))
    return {"skeletal": 1, "canvas": {"width": draw(size), "height": draw(size)},
            "strokes": strokes, "items": items}


@st.composite
def svg_definitions(draw):
    """An SVG stroke definition: a backbone line, flesh elements, transforms, anchors."""
    parts = []
    if draw(st.booleans()):
        parts.append(f'<line id="backbone" x1="{draw(coord):g}" y1="{draw(coord):g}" '
                     f'x2="{draw(coord):g}" y2="{draw(coord):g}"/>')
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["path", "rect", "circle", "polygon", "g"]))
        attrs = ""
        if draw(st.booleans()):
            attrs += f' transform="{draw(st.sampled_from(["scale", "rotate", "translate"]))}' \
                     f'({draw(coord):g})"'
        if draw(st.integers(0, 3)) == 0:
            attrs += f' data-anchor="{draw(st.sampled_from(["start", "end", "0.5", "1e308,0"]))}"'
        if kind == "path":
            parts.append(f'<path d="{draw(path_data())}"{attrs}/>')
        elif kind == "rect":
            parts.append(f'<rect x="{draw(coord):g}" y="{draw(coord):g}" width="{draw(size):g}" '
                         f'height="{draw(size):g}" rx="{draw(size):g}"{attrs}/>')
        elif kind == "circle":
            parts.append(f'<circle cx="{draw(coord):g}" cy="{draw(coord):g}" r="{draw(size):g}"'
                         f'{attrs}/>')
        elif kind == "polygon":
            n = draw(st.integers(1, 5))
            pts = " ".join(f"{draw(coord):g},{draw(coord):g}" for _ in range(n))
            parts.append(f'<polygon points="{pts}"{attrs}/>')
        else:
            parts.append(f'<g{attrs}><rect width="{draw(size):g}" height="{draw(size):g}"/></g>')
    box = " ".join(f"{v:g}" for v in (draw(coord), draw(coord), draw(size), draw(size)))
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{box}">' + "".join(parts)
            + "</svg>")


__all__ = ["NON_FINITE", "documents", "svg_definitions"]
