"""CSS colour parsing, checked against the CSS Color spec and against resvg."""

from __future__ import annotations

import numpy as np
import pytest
import resvg_py
import skia

from skeletal.errors import InputError
from skeletal.model.colour import NAMED_COLOURS, parse_colour

# The 147 SVG 1.1 / CSS Color 3 keywords ("extended colour keywords"); CSS Color 4
# adds rebeccapurple. Values below are the spec's own RGB triples.
SVG_NAMES = """
aliceblue antiquewhite aqua aquamarine azure beige bisque black blanchedalmond blue
blueviolet brown burlywood cadetblue chartreuse chocolate coral cornflowerblue cornsilk
crimson cyan darkblue darkcyan darkgoldenrod darkgray darkgreen darkgrey darkkhaki
darkmagenta darkolivegreen darkorange darkorchid darkred darksalmon darkseagreen
darkslateblue darkslategray darkslategrey darkturquoise darkviolet deeppink deepskyblue
dimgray dimgrey dodgerblue firebrick floralwhite forestgreen fuchsia gainsboro ghostwhite
gold goldenrod gray grey green greenyellow honeydew hotpink indianred indigo ivory khaki
lavender lavenderblush lawngreen lemonchiffon lightblue lightcoral lightcyan
lightgoldenrodyellow lightgray lightgreen lightgrey lightpink lightsalmon lightseagreen
lightskyblue lightslategray lightslategrey lightsteelblue lightyellow lime limegreen linen
magenta maroon mediumaquamarine mediumblue mediumorchid mediumpurple mediumseagreen
mediumslateblue mediumspringgreen mediumturquoise mediumvioletred midnightblue mintcream
mistyrose moccasin navajowhite navy oldlace olive olivedrab orange orangered orchid
palegoldenrod palegreen paleturquoise palevioletred papayawhip peachpuff peru pink plum
powderblue purple red rosybrown royalblue saddlebrown salmon sandybrown seagreen seashell
sienna silver skyblue slateblue slategray slategrey snow springgreen steelblue tan teal
thistle tomato turquoise violet wheat white whitesmoke yellow yellowgreen
""".split()

SPEC = [
    # named colours (CSS Color 3, section 4.3)
    ("black", (0, 0, 0, 1)),
    ("white", (255, 255, 255, 1)),
    ("red", (255, 0, 0, 1)),
    ("lime", (0, 255, 0, 1)),
    ("green", (0, 128, 0, 1)),
    ("navy", (0, 0, 128, 1)),
    ("aliceblue", (240, 248, 255, 1)),
    ("cornflowerblue", (100, 149, 237, 1)),
    ("darkgoldenrod", (184, 134, 11, 1)),
    ("lightgoldenrodyellow", (250, 250, 210, 1)),
    ("mediumspringgreen", (0, 250, 154, 1)),
    ("papayawhip", (255, 239, 213, 1)),
    ("yellowgreen", (154, 205, 50, 1)),
    ("grey", (128, 128, 128, 1)),
    ("rebeccapurple", (102, 51, 153, 1)),
    ("  ReD ", (255, 0, 0, 1)),
    ("transparent", (0, 0, 0, 0)),
    # hex notations (section 4.2.1; 4- and 8-digit forms from CSS Color 4)
    ("#f00", (255, 0, 0, 1)),
    ("#FFF", (255, 255, 255, 1)),
    ("#0f08", (0, 255, 0, 0x88 / 255)),
    ("#ff0000", (255, 0, 0, 1)),
    ("#6495ED", (100, 149, 237, 1)),
    ("#00000080", (0, 0, 0, 0x80 / 255)),
    # rgb() / rgba() (sections 4.2.1, 4.2.2); out-of-range values are clipped
    ("rgb(255,0,0)", (255, 0, 0, 1)),
    ("rgb(100%, 0%, 0%)", (255, 0, 0, 1)),
    ("rgb(300,0,0)", (255, 0, 0, 1)),
    ("rgb(255,-10,0)", (255, 0, 0, 1)),
    ("rgb(110%, 0%, 0%)", (255, 0, 0, 1)),
    ("rgb(50%, 25%, 0%)", (127.5, 63.75, 0, 1)),
    ("rgba(255,0,0,0.2)", (255, 0, 0, 0.2)),
    ("rgba(100%,0%,0%,0.2)", (255, 0, 0, 0.2)),
    ("rgba(0, 0, 255, 50%)", (0, 0, 255, 0.5)),
    ("rgb(0 0 255 / 0.25)", (0, 0, 255, 0.25)),
    ("rgba(0,0,0,2)", (0, 0, 0, 1)),
    # hsl() / hsla() examples of section 4.2.4
    ("hsl(0, 100%, 50%)", (255, 0, 0, 1)),
    ("hsl(120, 100%, 50%)", (0, 255, 0, 1)),
    ("hsl(120, 100%, 25%)", (0, 127.5, 0, 1)),
    ("hsl(120, 100%, 75%)", (127.5, 255, 127.5, 1)),
    ("hsl(120, 75%, 75%)", (143.4375, 239.0625, 143.4375, 1)),
    ("hsl(240, 100%, 50%)", (0, 0, 255, 1)),
    ("hsl(480, 100%, 50%)", (0, 255, 0, 1)),
    ("hsl(-120, 100%, 50%)", (0, 0, 255, 1)),
    ("hsl(0.5turn, 100%, 50%)", (0, 255, 255, 1)),
    ("hsl(0, 0%, 50%)", (127.5, 127.5, 127.5, 1)),
    ("hsla(120, 100%, 50%, 0.5)", (0, 255, 0, 0.5)),
    ("hsl(120 100% 50% / 25%)", (0, 255, 0, 0.25)),
]


@pytest.mark.parametrize(("text", "expected"), SPEC)
def test_spec_values(text, expected):
    got = parse_colour(text)
    want = (expected[0] / 255, expected[1] / 255, expected[2] / 255, expected[3])
    assert got == pytest.approx(want, abs=1e-9)


def test_all_svg_names_known():
    assert len(SVG_NAMES) == 147
    assert set(SVG_NAMES) <= set(NAMED_COLOURS)
    for name in SVG_NAMES:
        r, g, b, a = parse_colour(name.upper())
        assert a == 1.0
        assert all(0 <= c <= 1 for c in (r, g, b))


def _resvg_colours(texts: list[str]) -> np.ndarray:
    """The unpremultiplied RGBA resvg paints for each colour text, ``(n, 4)`` uint8."""
    rects = "".join(
        f'<rect x="{i}" y="0" width="1" height="1" fill="{t}"/>' for i, t in enumerate(texts)
    )
    svg = (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{len(texts)}" height="1" '
        f'shape-rendering="crispEdges">{rects}</svg>'
    )
    # skia decodes lazily: hand it its own copy of the bytes
    image = skia.Image.MakeFromEncoded(
        skia.Data.MakeWithCopy(resvg_py.svg_to_bytes(svg_string=svg))
    )
    rgba = image.toarray(colorType=skia.kRGBA_8888_ColorType, alphaType=skia.kUnpremul_AlphaType)
    return rgba[0]


def test_every_svg_name_agrees_with_resvg():
    names = SVG_NAMES  # resvg predates rebeccapurple
    painted = _resvg_colours(names)
    for name, px in zip(names, painted, strict=True):
        want = np.round(np.array(parse_colour(name)) * 255)
        assert np.array_equal(px, want), name


def test_functional_forms_agree_with_resvg():
    # opaque functional and hex forms; resvg knows no angle units
    texts = [
        t
        for t, c in SPEC
        if c[3] == 1 and t.strip().lower() not in NAMED_COLOURS and "turn" not in t
    ]
    painted = _resvg_colours([t.strip() for t in texts])
    for text, px in zip(texts, painted, strict=True):
        want = np.array(parse_colour(text)) * 255
        assert np.abs(px - want).max() <= 1.0, text  # resvg rounds 127.5 either way


@pytest.mark.parametrize(
    "text",
    [
        "",
        "none",
        "notacolour",
        "#12",
        "#12345",
        "#ggg",
        "rgb(1,2)",
        "rgb(1,2,3,4,5)",
        "rgb(10%,2,3)",
        "rgb(a,b,c)",
        "rgb(1 2 3 / )",
        "rgb(1, 2, 3 / 0.5)",
        "hsl(120, 100, 50)",
        "hsl(120deg%, 100%, 50%)",
        "cmyk(0,0,0,0)",
        "rgb(nan, 0, 0)",
    ],
)
def test_unknown_raises_input_error(text):
    with pytest.raises(InputError, match="not a colour"):
        parse_colour(text)


def test_non_string_raises_input_error():
    with pytest.raises(InputError, match="not a colour"):
        parse_colour(None)  # type: ignore[arg-type]
