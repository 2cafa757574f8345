"""Mutations of documents and SVG text: hostile numbers, wrong types, dropped and repeated
parts. Pure functions of a ``random.Random``, so that hypothesis (through
``st.randoms()``) and the long campaign share them."""

from __future__ import annotations

import copy
import json
import random
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SVG_DATA = ROOT / "tests" / "data"

#: Numbers that broke or might break a stage: huge and tiny magnitudes, integers past
#: float and int64 range, signed zero, near-bounds, non-finite literals.
HOSTILE_NUMBERS = (
    0, -0.0, 1, -1, 0.5, 1e-300, -1e-300, 1e-9, 1e-10, 1e9, 1e9 + 1, -1e9, 1e12, 1e308,
    -1e308, 5e-324, 2**53 + 1, 2**63, -(2**63), 2**64, int("9" * 300), -int("9" * 300),
    3, 7, 100, 1000, 10_000_000,
)
NON_FINITE = ("NaN", "Infinity", "-Infinity")
ODD_VALUES = (None, True, False, "", "x", "none", [], {}, [1], [[0, 0]], [[0, 0], [1e-9, 0]],
              "M 0 0", "M 0 0 L 1e308 0", "#zzz", "library:nothing", "/dev/zero", "/dev/urandom",
              ".", "..", "data:,", "data:image/png;base64,AAAA")


def example_documents() -> list[Path]:
    """The shipped example documents (top level and gallery)."""
    return sorted(EXAMPLES.glob("*.json")) + sorted((EXAMPLES / "gallery").glob("*.json"))


def example_svgs() -> list[Path]:
    return sorted(SVG_DATA.rglob("*.svg")) + sorted((ROOT / "src" / "skeletal" / "library")
                                                    .glob("*.svg"))


def _leaves(value, path=()):
    """``(path, value)`` of every node, depth first."""
    yield path, value
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _leaves(v, path + (i,))


def _set(doc, path, value):
    target = doc
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


def hostile_value(rng: random.Random, old=None):
    r = rng.random()
    if isinstance(old, int | float) and not isinstance(old, bool) and r < 0.25:
        scaled = old * 10 ** rng.randint(1, 40)
        return rng.choice((old * 1e9, -old, old + 1e-12, old * 1e-12, scaled))
    if r < 0.75:
        return rng.choice(HOSTILE_NUMBERS)
    return copy.deepcopy(rng.choice(ODD_VALUES))


def mutate_document(doc: dict, rng: random.Random, count: int = 3) -> dict:
    """``doc`` with ``count`` random changes: a value replaced, a key dropped, a list item
    repeated many times or removed, a key added."""
    doc = copy.deepcopy(doc)
    for _ in range(count):
        nodes = list(_leaves(doc))[1:]
        if not nodes:
            break
        path, value = rng.choice(nodes)
        op = rng.random()
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        if op < 0.6:
            _set(doc, path, hostile_value(rng, value))
        elif op < 0.7 and isinstance(parent, dict):
            del parent[path[-1]]
        elif op < 0.8 and isinstance(parent, list):
            parent[path[-1]:path[-1]] = [copy.deepcopy(value)] * rng.choice((1, 10, 1000))
        elif op < 0.85 and isinstance(parent, list) and len(parent) > 1:
            del parent[path[-1]]
        elif op < 0.9 and isinstance(value, dict):
            value[rng.choice(("extra", "type", "svg", "href", "recursion", "anchor"))] = \
                hostile_value(rng)
        elif isinstance(value, str):
            _set(doc, path, _mutate_text(value, rng))
        else:
            _set(doc, path, hostile_value(rng, value))
    return doc


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", re.IGNORECASE)


def _mutate_text(text: str, rng: random.Random) -> str:
    """Text with a number replaced by a hostile one, or cut, or doubled."""
    numbers = list(_NUMBER.finditer(text))
    r = rng.random()
    if numbers and r < 0.7:
        m = rng.choice(numbers)
        new = rng.choice(("1e308", "1e-300", "NaN", "inf", "9" * 400, "-0", "1e9", "0",
                          "18446744073709551616"))
        return text[:m.start()] + new + text[m.end():]
    if r < 0.85:
        return text[: rng.randint(0, len(text))]
    return text + text


def mutate_svg(text: str, rng: random.Random, count: int = 3) -> str:
    """SVG text with numbers made hostile, elements repeated or attributes added."""
    for _ in range(count):
        r = rng.random()
        if r < 0.6:
            text = _mutate_text(text, rng)
        elif r < 0.8:
            extra = rng.choice((' transform="scale(1e300)"', ' transform="matrix(0 0 0 0 0 0)"',
                                ' stroke-width="1e308"', ' data-anchor="1e308"',
                                ' data-anchor="nan,1"', ' id="backbone"', ' id="thickness"',
                                ' opacity="NaN"'))
            text = re.sub(r"(<(?:path|rect|circle|line|polygon)\b)",
                          lambda m, extra=extra: m.group(1) + extra, text, count=1)
        else:
            m = re.search(r"<(path|rect|circle|ellipse|line|polygon|polyline)\b[^>]*/>", text)
            if m:
                text = text[:m.end()] + m.group(0) * rng.choice((2, 50)) + text[m.end():]
    return text


def load_example(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def example_pngs() -> list[Path]:
    """The shipped example images."""
    return sorted(EXAMPLES.rglob("*.png"))


def mutate_png(data: bytes, rng: random.Random, count: int = 2) -> bytes:
    """PNG bytes with header sizes made hostile, bytes flipped, chunks cut or repeated.

    The header's CRC is recomputed after a size change, so that a decoder trusts it
    (a decompression bomb: a tiny file declaring a huge image)."""
    import struct
    import zlib

    out = bytearray(data)
    for _ in range(count):
        r = rng.random()
        if r < 0.35 and len(out) >= 33:
            w, h = (rng.choice((0, 1, 2**16, 2**31 - 1, 2**32 - 1, 10**5)) for _ in range(2))
            out[16:24] = struct.pack(">II", w, h)
            out[29:33] = struct.pack(">I", zlib.crc32(bytes(out[12:29])) & 0xFFFFFFFF)
        elif r < 0.6 and out:
            for _ in range(rng.randint(1, 16)):
                i = rng.randrange(len(out))
                out[i] = rng.randrange(256)
        elif r < 0.8:
            out = out[: rng.randint(0, len(out))]
        else:
            at = rng.randint(8, max(8, len(out)))
            out = out[:at] + out[8:at] + out[at:]
    return bytes(out)
