"""One animated SVG (SMIL) from the SVG documents of the frames.

When every frame has the same elements with the same attribute names (the
usual case: the same shapes moving), the first frame is kept and each
attribute that changes gets an ``<animate>`` with one value per frame at
``keyTimes`` ``k/n``: path data that keeps its commands in every frame
interpolates linearly between frames (``calcMode="linear"``), everything else
switches (``calcMode="discrete"``). Otherwise (shapes appear or vanish) every
frame becomes a group shown only around its own time, with its ids prefixed
``fK-`` so they stay unique. Either way the picture at ``t = k/fps`` is
exactly frame ``k``; the animation repeats indefinitely.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from skeletal.errors import PathDataError
from skeletal.geometry.tween import commands

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
_URL = re.compile(r"url\(#([^)]+)\)")


def animated_svg(frames: list[str], fps: float) -> str:
    """The text of an SVG that plays ``frames`` (SVG documents) at ``fps``."""
    ET.register_namespace("", SVG_NS)
    ET.register_namespace("xlink", XLINK_NS)
    roots = [ET.fromstring(text.encode("utf-8")) for text in frames]
    timing = _Timing(len(roots), fps)
    if all(_structure(r) == _structure(roots[0]) for r in roots[1:]):
        root = _morph(roots, timing)
    else:
        root = _switch(roots, timing)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")


class _Timing:
    """Key times of ``n`` frames in one loop of ``n / fps`` seconds.

    Interpolated values sit at ``k/n`` (frame ``k`` exactly at ``t = k/fps``).
    Switched values change half-way between frames (frame ``k`` from
    ``(k - ½)/n`` to ``(k + ½)/n``, frame 0 again in the last half frame), so a
    player whose clock rounds ``k/fps`` a little down still shows frame ``k``.
    """

    def __init__(self, n: int, fps: float):
        self.n = n
        self.dur = f"{n / fps!r}s"

    def attrs(self, name: str, values: list[str], mode: str) -> dict:
        n = self.n
        if mode == "linear":  # hold the last frame until the end of the loop
            times = [k / n for k in range(n)] + [1.0]
            values = values + values[-1:]
        else:
            times = [0.0] + [(k - 0.5) / n for k in range(1, n)] + [(n - 0.5) / n]
            values = values + values[:1]
        return {"attributeName": name, "values": ";".join(values),
                "keyTimes": ";".join(format(t, ".12g") for t in times),
                "dur": self.dur, "calcMode": mode, "repeatCount": "indefinite"}


def _structure(root: ET.Element) -> list:
    return [(e.tag, tuple(sorted(e.attrib))) for e in root.iter()]


def _morph(roots: list[ET.Element], timing: _Timing) -> ET.Element:
    base = roots[0]
    columns = [list(r.iter()) for r in roots]
    for i, element in enumerate(columns[0]):
        if i == 0:
            continue  # the root: same canvas in every frame
        for name in sorted(element.attrib):
            values = [col[i].attrib[name] for col in columns]
            if all(v == values[0] for v in values):
                continue
            mode = "linear" if name == "d" and _same_commands(values) else "discrete"
            ET.SubElement(element, f"{{{SVG_NS}}}animate", timing.attrs(name, values, mode))
    return base


def _same_commands(values: list[str]) -> bool:
    try:
        first = commands(values[0])
        return all(commands(v) == first for v in values[1:])
    except PathDataError:
        return False


def _switch(roots: list[ET.Element], timing: _Timing) -> ET.Element:
    root = ET.Element(roots[0].tag, roots[0].attrib)
    for k, frame in enumerate(roots):
        _prefix_ids(frame, f"f{k}-")
        group = ET.SubElement(root, f"{{{SVG_NS}}}g", {"display": "inline" if k == 0 else "none"})
        group.extend(list(frame))
        ET.SubElement(group, f"{{{SVG_NS}}}animate", _shown_during(k, timing))
    return root


def _shown_during(k: int, timing: _Timing) -> dict:
    n = timing.n
    values = ["none"] * n
    values[k] = "inline"
    return timing.attrs("display", values, "discrete")


def _prefix_ids(root: ET.Element, prefix: str) -> None:
    for e in root.iter():
        for name, value in list(e.attrib.items()):
            if name == "id":
                e.set(name, prefix + value)
            elif "url(#" in value:
                e.set(name, _URL.sub(lambda m: f"url(#{prefix}{m.group(1)})", value))
            elif name.endswith("href") and value.startswith("#"):
                e.set(name, "#" + prefix + value[1:])
