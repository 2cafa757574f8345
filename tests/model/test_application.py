"""Application and Stroke construction reject bad input with specific errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skeletal.errors import GeometryError, InputError, PathDataError, SkeletalError
from skeletal.geometry.path import Subpath
from skeletal.model import Application, PathShape, Stroke


def square_stroke() -> Stroke:
    ring = Subpath.polyline([[0, -5], [100, -5], [100, 5], [0, 5]], closed=True)
    return Stroke.create([[0, 0], [100, 0]], [PathShape((ring,))])


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"width": math.nan}, InputError, "width"),
        ({"width": math.inf}, InputError, "width"),
        ({"width": 0.0}, InputError, "non-zero"),
        ({"shear": 95.0}, InputError, "shear"),
        ({"joint": "sharp"}, InputError, "joint: expected one of mitre, bevel, round"),
        ({"style": "noodle"}, InputError, "style: expected one of sausage, ribbon"),
        ({"mitre_limit": 0.5}, InputError, "at least 1"),
        ({"tolerance": -1.0}, InputError, "positive"),
        ({"reference_points": [[0.6, 0.5], [0.4, 0.7]]}, InputError, "increasing"),
        ({"reference_points": [[1.2, 0.5]]}, InputError, "between 0 and 1"),
        ({"width_profile": [[0.5, 1], [0.2, 1]]}, InputError, "increasing"),
    ],
)
def test_bad_parameters(kwargs, error, words):
    with pytest.raises(error, match=words):
        Application(square_stroke(), "M0 0 L100 0", **kwargs)


@pytest.mark.parametrize(
    ("path", "error"),
    [("M0 0", GeometryError), ([[1, 2]], GeometryError), ("M0 0 L 1 x", PathDataError),
     ([[0, 0], [math.nan, 1]], GeometryError), ("M0 0 L1 1 M2 2 L3 3", GeometryError)],
)
def test_bad_paths(path, error):
    with pytest.raises(error):
        Application(square_stroke(), path)


def test_bad_strokes():
    ring = (Subpath.polyline([[0, 0], [1, 0], [1, 1]], closed=True),)
    with pytest.raises(GeometryError, match="zero length"):
        Stroke.create([[0, 0], [0, 0]], [PathShape(ring)])
    with pytest.raises(GeometryError, match="no flesh"):
        Stroke.create([[0, 0], [1, 0]], [])
    with pytest.raises(GeometryError, match="thickness"):
        Stroke.create([[0, 0], [1, 0]], [PathShape(ring)], thickness=0.0)
    flat = (Subpath.polyline([[0, 0], [1, 0]]),)
    with pytest.raises(GeometryError, match="lateral extent"):
        Stroke.create([[0, 0], [1, 0]], [PathShape(flat)])
    with pytest.raises(GeometryError):
        Stroke.create([[0, 0], [np.nan, 0]], [PathShape(ring)])


def test_every_error_is_a_skeletal_error():
    for cls in (InputError, GeometryError, PathDataError):
        assert issubclass(cls, SkeletalError)
