"""The Python API raises only SkeletalError subclasses for bad values (the issue's list,
and neighbours of each), naming the argument."""

from __future__ import annotations

import math

import numpy as np
import pytest

import skeletal
from skeletal.api import apply, load, load_stroke, render_bytes, save
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.model import Application, PathShape, Stroke
from tests.reliability.helpers import EXAMPLES

SQUARE = PathShape((Subpath.polyline(np.array([[0, -5], [100, -5], [100, 5], [0, 5]], float),
                                     closed=True),))
BACKBONE = [[0, 0], [100, 0]]


def stroke():
    return Stroke.create(BACKBONE, [SQUARE])


CASES = {
    "non-string stroke name": (lambda: Stroke.create(BACKBONE, [SQUARE], name=5), "name"),
    "apply(None)": (lambda: apply(None), "apply"),
    "flesh=[1]": (lambda: Stroke.create(BACKBONE, [1]), "flesh/0"),
    "flesh=None": (lambda: Stroke.create(BACKBONE, None), "flesh"),
    "save(doc, None)": (lambda: save(load(EXAMPLES / "joints.json"), None), "path"),
    "load_stroke([1])": (lambda: load_stroke([1]), "load_stroke"),
    "canvas NaN": (lambda: render_bytes(load(EXAMPLES / "joints.json"), ".svg",
                                        canvas={"width": math.nan, "height": 10}),
                   "canvas/width"),
    "canvas 1e308": (lambda: render_bytes(load(EXAMPLES / "joints.json"), ".svg",
                                          canvas={"width": 1e308, "height": 10}),
                     "canvas/width"),
    'Stroke.create("abc", [])': (lambda: Stroke.create("abc", []), "backbone"),
    'width_profile="x"': (lambda: Application(stroke(), "M 0 0 L 10 0", width_profile="x"),
                          "width_profile"),
    "reference_points text": (lambda: Application(stroke(), "M 0 0 L 10 0",
                                                  reference_points="ab"), "reference_points"),
    "stroke of an application": (lambda: Application("pen", "M 0 0 L 1 0"), "stroke"),
    "thickness text": (lambda: Stroke.create(BACKBONE, [SQUARE], thickness="x"), "thickness"),
    "ragged backbone": (lambda: Stroke.create([[0, 0], [1]], [SQUARE]), "backbone"),
    "anchors of ints": (lambda: Stroke.create(BACKBONE, [SQUARE], anchors=[1]), "anchors"),
    "recursion of an int": (lambda: Stroke.create(BACKBONE, [SQUARE], recursion=5),
                            "recursion"),
    "path past the bound": (lambda: Application(stroke(), "M 0 0 L 1e300 0"), "path"),
    "width past the bound": (lambda: Application(stroke(), "M 0 0 L 1 0", width=1e300),
                             "width"),
    "format None": (lambda: render_bytes(load(EXAMPLES / "joints.json"), None), "format"),
    "limit negative": (lambda: render_bytes(load(EXAMPLES / "joints.json"), ".svg", limit=-1),
                       "limit"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_values_raise_skeletal_errors(name):
    call, where = CASES[name]
    with pytest.raises(InputError) as info:
        call()
    assert isinstance(info.value, skeletal.SkeletalError)
    assert where in str(info.value), str(info.value)
