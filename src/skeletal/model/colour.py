"""CSS colour strings to RGBA floats, shared by every renderer.

Accepted forms (case-insensitive, surrounding white space ignored): the 147
SVG/CSS named colours plus ``rebeccapurple`` and ``transparent``; ``#rgb``,
``#rgba``, ``#rrggbb``, ``#rrggbbaa``; ``rgb()``/``rgba()`` with numbers
(0..255) or percentages and an optional alpha (number 0..1 or percentage);
``hsl()``/``hsla()`` with the hue in degrees (optionally with a ``deg``,
``rad``, ``grad`` or ``turn`` unit). Both the comma form ``rgb(1, 2, 3)`` and
the space form ``rgb(1 2 3 / 50%)`` are read. Out-of-range components are
clamped, as CSS does. ``currentColor`` is the inherited ``color`` (black by
default). This is the one colour parser: JSON documents, SVG import and every
renderer read colours through it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from functools import lru_cache

from skeletal.errors import InputError

RGBA = tuple[float, float, float, float]

NAMED_COLOURS: dict[str, tuple[int, int, int]] = {
    "aliceblue": (240, 248, 255),
    "antiquewhite": (250, 235, 215),
    "aqua": (0, 255, 255),
    "aquamarine": (127, 255, 212),
    "azure": (240, 255, 255),
    "beige": (245, 245, 220),
    "bisque": (255, 228, 196),
    "black": (0, 0, 0),
    "blanchedalmond": (255, 235, 205),
    "blue": (0, 0, 255),
    "blueviolet": (138, 43, 226),
    "brown": (165, 42, 42),
    "burlywood": (222, 184, 135),
    "cadetblue": (95, 158, 160),
    "chartreuse": (127, 255, 0),
    "chocolate": (210, 105, 30),
    "coral": (255, 127, 80),
    "cornflowerblue": (100, 149, 237),
    "cornsilk": (255, 248, 220),
    "crimson": (220, 20, 60),
    "cyan": (0, 255, 255),
    "darkblue": (0, 0, 139),
    "darkcyan": (0, 139, 139),
    "darkgoldenrod": (184, 134, 11),
    "darkgray": (169, 169, 169),
    "darkgreen": (0, 100, 0),
    "darkgrey": (169, 169, 169),
    "darkkhaki": (189, 183, 107),
    "darkmagenta": (139, 0, 139),
    "darkolivegreen": (85, 107, 47),
    "darkorange": (255, 140, 0),
    "darkorchid": (153, 50, 204),
    "darkred": (139, 0, 0),
    "darksalmon": (233, 150, 122),
    "darkseagreen": (143, 188, 143),
    "darkslateblue": (72, 61, 139),
    "darkslategray": (47, 79, 79),
    "darkslategrey": (47, 79, 79),
    "darkturquoise": (0, 206, 209),
    "darkviolet": (148, 0, 211),
    "deeppink": (255, 20, 147),
    "deepskyblue": (0, 191, 255),
    "dimgray": (105, 105, 105),
    "dimgrey": (105, 105, 105),
    "dodgerblue": (30, 144, 255),
    "firebrick": (178, 34, 34),
    "floralwhite": (255, 250, 240),
    "forestgreen": (34, 139, 34),
    "fuchsia": (255, 0, 255),
    "gainsboro": (220, 220, 220),
    "ghostwhite": (248, 248, 255),
    "gold": (255, 215, 0),
    "goldenrod": (218, 165, 32),
    "gray": (128, 128, 128),
    "grey": (128, 128, 128),
    "green": (0, 128, 0),
    "greenyellow": (173, 255, 47),
    "honeydew": (240, 255, 240),
    "hotpink": (255, 105, 180),
    "indianred": (205, 92, 92),
    "indigo": (75, 0, 130),
    "ivory": (255, 255, 240),
    "khaki": (240, 230, 140),
    "lavender": (230, 230, 250),
    "lavenderblush": (255, 240, 245),
    "lawngreen": (124, 252, 0),
    "lemonchiffon": (255, 250, 205),
    "lightblue": (173, 216, 230),
    "lightcoral": (240, 128, 128),
    "lightcyan": (224, 255, 255),
    "lightgoldenrodyellow": (250, 250, 210),
    "lightgray": (211, 211, 211),
    "lightgreen": (144, 238, 144),
    "lightgrey": (211, 211, 211),
    "lightpink": (255, 182, 193),
    "lightsalmon": (255, 160, 122),
    "lightseagreen": (32, 178, 170),
    "lightskyblue": (135, 206, 250),
    "lightslategray": (119, 136, 153),
    "lightslategrey": (119, 136, 153),
    "lightsteelblue": (176, 196, 222),
    "lightyellow": (255, 255, 224),
    "lime": (0, 255, 0),
    "limegreen": (50, 205, 50),
    "linen": (250, 240, 230),
    "magenta": (255, 0, 255),
    "maroon": (128, 0, 0),
    "mediumaquamarine": (102, 205, 170),
    "mediumblue": (0, 0, 205),
    "mediumorchid": (186, 85, 211),
    "mediumpurple": (147, 112, 219),
    "mediumseagreen": (60, 179, 113),
    "mediumslateblue": (123, 104, 238),
    "mediumspringgreen": (0, 250, 154),
    "mediumturquoise": (72, 209, 204),
    "mediumvioletred": (199, 21, 133),
    "midnightblue": (25, 25, 112),
    "mintcream": (245, 255, 250),
    "mistyrose": (255, 228, 225),
    "moccasin": (255, 228, 181),
    "navajowhite": (255, 222, 173),
    "navy": (0, 0, 128),
    "oldlace": (253, 245, 230),
    "olive": (128, 128, 0),
    "olivedrab": (107, 142, 35),
    "orange": (255, 165, 0),
    "orangered": (255, 69, 0),
    "orchid": (218, 112, 214),
    "palegoldenrod": (238, 232, 170),
    "palegreen": (152, 251, 152),
    "paleturquoise": (175, 238, 238),
    "palevioletred": (219, 112, 147),
    "papayawhip": (255, 239, 213),
    "peachpuff": (255, 218, 185),
    "peru": (205, 133, 63),
    "pink": (255, 192, 203),
    "plum": (221, 160, 221),
    "powderblue": (176, 224, 230),
    "purple": (128, 0, 128),
    "rebeccapurple": (102, 51, 153),
    "red": (255, 0, 0),
    "rosybrown": (188, 143, 143),
    "royalblue": (65, 105, 225),
    "saddlebrown": (139, 69, 19),
    "salmon": (250, 128, 114),
    "sandybrown": (244, 164, 96),
    "seagreen": (46, 139, 87),
    "seashell": (255, 245, 238),
    "sienna": (160, 82, 45),
    "silver": (192, 192, 192),
    "skyblue": (135, 206, 235),
    "slateblue": (106, 90, 205),
    "slategray": (112, 128, 144),
    "slategrey": (112, 128, 144),
    "snow": (255, 250, 250),
    "springgreen": (0, 255, 127),
    "steelblue": (70, 130, 180),
    "tan": (210, 180, 140),
    "teal": (0, 128, 128),
    "thistle": (216, 191, 216),
    "tomato": (255, 99, 71),
    "turquoise": (64, 224, 208),
    "violet": (238, 130, 238),
    "wheat": (245, 222, 179),
    "white": (255, 255, 255),
    "whitesmoke": (245, 245, 245),
    "yellow": (255, 255, 0),
    "yellowgreen": (154, 205, 50),
}

_NUM = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_FUNC = re.compile(r"^(rgba?|hsla?)\(\s*(.*?)\s*\)$")
_HEX = re.compile(r"^#([0-9a-f]{3,4}|[0-9a-f]{6}|[0-9a-f]{8})$")
_COMPONENT = re.compile(rf"^({_NUM})(%|deg|rad|grad|turn)?$")
_HUE_UNITS = {None: 1.0, "deg": 1.0, "rad": 180.0 / math.pi, "grad": 0.9, "turn": 360.0}


def _clamp(v: float) -> float:
    return min(1.0, max(0.0, v))


def _bad(text: str, why: str) -> InputError:
    return InputError(
        f"not a colour: {text!r} ({why}); expected a CSS colour name, #rgb, #rrggbb, "
        "#rrggbbaa, rgb()/rgba() or hsl()/hsla()"
    )


def _split_args(text: str, body: str) -> tuple[list[str], str | None]:
    """Components and the alpha of either the comma or the space/slash syntax."""
    if "," in body:
        if "/" in body:
            raise _bad(text, "mixes commas and '/'")
        parts = [p.strip() for p in body.split(",")]
        if len(parts) == 4:
            return parts[:3], parts[3]
        return parts, None
    main, slash, alpha = body.partition("/")
    parts = main.split()
    if slash:
        alpha = alpha.strip()
        if not alpha or len(alpha.split()) != 1:
            raise _bad(text, "expected one alpha value after '/'")
        return parts, alpha
    return parts, None


def _component(text: str, token: str) -> tuple[float, str | None]:
    m = _COMPONENT.match(token)
    if not m:
        raise _bad(text, f"cannot read {token!r}")
    value = float(m.group(1))
    if not math.isfinite(value):
        raise _bad(text, f"cannot read {token!r}")
    return value, m.group(2)


def _alpha(text: str, token: str | None) -> float:
    if token is None:
        return 1.0
    value, unit = _component(text, token)
    if unit not in (None, "%"):
        raise _bad(text, f"alpha {token!r} must be a number or a percentage")
    return _clamp(value / 100.0 if unit == "%" else value)


def _rgb(text: str, parts: list[str]) -> tuple[float, float, float]:
    values = [_component(text, p) for p in parts]
    units = {u for _, u in values}
    if not units <= {None, "%"} or len(units) != 1:
        raise _bad(text, "rgb() components must be all numbers or all percentages")
    div = 100.0 if "%" in units else 255.0
    r, g, b = (_clamp(v / div) for v, _ in values)
    return r, g, b


def _hsl(text: str, parts: list[str]) -> tuple[float, float, float]:
    (h, hu), (s, su), (lt, lu) = (_component(text, p) for p in parts)
    if hu not in _HUE_UNITS or su != "%" or lu != "%":
        raise _bad(text, "hsl() takes a hue (degrees) and two percentages")
    h = (h * _HUE_UNITS[hu]) % 360.0 / 360.0
    s, lt = _clamp(s / 100.0), _clamp(lt / 100.0)
    # CSS Color 3, section 4.2.4: HSL to RGB.
    m2 = lt * (s + 1.0) if lt <= 0.5 else lt + s - lt * s
    m1 = lt * 2.0 - m2

    def hue(t: float) -> float:
        t %= 1.0
        if t * 6.0 < 1.0:
            return m1 + (m2 - m1) * t * 6.0
        if t * 2.0 < 1.0:
            return m2
        if t * 3.0 < 2.0:
            return m1 + (m2 - m1) * (2.0 / 3.0 - t) * 6.0
        return m1

    return hue(h + 1.0 / 3.0), hue(h), hue(h - 1.0 / 3.0)


@lru_cache(maxsize=1024)
def _parse(key: str, text: str) -> RGBA:
    if key == "transparent":
        return (0.0, 0.0, 0.0, 0.0)
    named = NAMED_COLOURS.get(key)
    if named is not None:
        return (named[0] / 255.0, named[1] / 255.0, named[2] / 255.0, 1.0)
    m = _HEX.match(key)
    if m:
        digits = m.group(1)
        if len(digits) <= 4:
            digits = "".join(c * 2 for c in digits)
        if len(digits) == 6:
            digits += "ff"
        r, g, b, a = (int(digits[i : i + 2], 16) / 255.0 for i in range(0, 8, 2))
        return (r, g, b, a)
    m = _FUNC.match(key)
    if m:
        func, body = m.groups()
        parts, alpha = _split_args(text, body)
        if len(parts) != 3:
            raise _bad(text, f"{func}() takes 3 components and an optional alpha")
        r, g, b = _rgb(text, parts) if func.startswith("rgb") else _hsl(text, parts)
        return (r, g, b, _alpha(text, alpha))
    if key.startswith("#"):
        raise _bad(text, "a hex colour has 3, 4, 6 or 8 hex digits")
    raise _bad(text, "unknown colour name")


def parse_colour(text: str, current: str | None = None) -> RGBA:
    """``(r, g, b, a)``, each in 0..1, of a CSS colour string.

    ``currentColor`` is the colour ``current`` (the inherited ``color``
    property; black, its initial value, when not given). Raises
    ``InputError`` naming the text if it is not a colour.
    """
    if not isinstance(text, str):
        raise InputError(f"not a colour: {text!r} (expected a CSS colour string)")
    key = text.strip().lower()
    if key == "currentcolor":
        return (0.0, 0.0, 0.0, 1.0) if current is None else parse_colour(current)
    return _parse(key, text)


def rgba_text(rgba: Iterable[float]) -> str:
    """``#rrggbb`` for an opaque colour, ``#rrggbbaa`` otherwise (components 0..1, each
    rounded to the nearest of 256 levels)."""
    levels = [round(255 * min(1.0, max(0.0, float(c)))) for c in rgba]
    text = "#{:02x}{:02x}{:02x}".format(*levels[:3])
    return text if levels[3] == 255 else text + f"{levels[3]:02x}"
