"""Gradients, bent gradients, dashes and layers survive geometry JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from skeletal.deform.apply import apply
from skeletal.errors import SkeletalError
from skeletal.geometry.svgpath import parse_path
from skeletal.io.geometry_json import geometry_to_picture, picture_to_geometry
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.paint import Gradient, Layer, MeshPaint


def _picture(path: str):
    g = Gradient("radial", (50, 0, 40, 40, 5, 0), ((0, 1, 0, 0, 1), (1, 0, 0, 1, 0.5)),
                 spread="reflect")
    layer = Layer(0.5, (1.5, 2.0))
    shapes = [PathShape(parse_path("M0 -10H100V10H0Z"), Style(fill=g, layers=(layer,))),
              PathShape(parse_path("M10 -5H60V5H10Z"), Style(layers=(layer,), role="clip")),
              PathShape(parse_path("M0 12H100"), Style(fill=None, stroke="red", dash=(4, 2),
                                                       stroke_mode="hairline"))]
    stroke = Stroke.create([[0, 0], [100, 0]], shapes, thickness=24)
    return apply(Application(stroke, parse_path(path)[0], width=24))


@pytest.mark.parametrize("path", ["M0 0L200 50", "M0 0A80 80 0 0 1 160 0"])
def test_round_trip(path):
    pic = _picture(path)
    data = json.loads(json.dumps(picture_to_geometry(pic)))
    back = geometry_to_picture(data)
    a, b = pic.shapes, back.shapes
    assert type(a[0].style.fill) is type(b[0].style.fill)
    assert isinstance(b[0].style.fill, MeshPaint if "A" in path else Gradient)
    fa = a[0].style.fill.gradient if isinstance(a[0].style.fill, MeshPaint) else a[0].style.fill
    fb = b[0].style.fill.gradient if isinstance(b[0].style.fill, MeshPaint) else b[0].style.fill
    assert fa == fb
    assert b[0].style.layers[0] is b[1].style.layers[0] and b[1].style.role == "clip"
    assert b[0].style.layers[0].opacity == 0.5
    np.testing.assert_allclose(b[0].style.layers[0].blur, a[0].style.layers[0].blur)
    assert b[2].style.dash == (4.0, 2.0)
    np.testing.assert_array_equal(back.coords, pic.coords)


@pytest.mark.parametrize("change", [
    lambda d: d["shapes"][0]["fill"].update(gradient="conic"),
    lambda d: d["shapes"][0]["fill"].update(stops=[]),
    lambda d: d["shapes"][0].update(layers=[7]),
    lambda d: d["layers"][0].update(opacity=3),
    lambda d: d["shapes"][2].update(role="clip"),
])
def test_bad_paints_and_layers_are_refused(change):
    data = json.loads(json.dumps(picture_to_geometry(_picture("M0 0L200 50"))))
    change(data)
    with pytest.raises(SkeletalError):
        geometry_to_picture(data)
