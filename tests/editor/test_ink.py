"""Pointer samples to applications: fitted paths checked with shapely, corners
kept, pressure and tilt mapped to profiles by their documented rules."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from skeletal.editor.ink import ink_item, simplify
from skeletal.errors import InputError
from skeletal.geometry.svgpath import parse_path


def curve_points(d: str, n: int = 30) -> np.ndarray:
    sp = parse_path(d)[0]
    t = np.linspace(0, 1, n)[:, None]
    out, p0 = [sp.start[None]], sp.start
    for c1, c2, e in sp.ctrl:
        out.append((1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t * t * c2
                   + t ** 3 * e)
        p0 = e
    return np.vstack(out)


@settings(max_examples=30, deadline=None)
@given(amp=st.floats(5, 80), turns=st.floats(0.3, 2.0), n=st.integers(20, 200))
def test_fitted_path_follows_the_samples(amp, turns, n):
    t = np.linspace(0, 1, n)
    samples = [[400 * x, amp * math.sin(2 * math.pi * turns * x)] for x in t]
    item = ink_item(samples, "library:rope", width=10, tolerance=1.0, pen=False)
    fitted = LineString(curve_points(item["path"]))
    drawn = LineString(samples)
    # thinning, one smoothing pass and fitting at tolerance 1 move the path a little
    assert drawn.hausdorff_distance(fitted) < 1.0 + amp * (2 * math.pi * turns / 400) ** 2 * 400
    assert len(parse_path(item["path"])[0].kinds) <= 3 + 4 * turns
    assert "width_profile" not in item and "shear_profile" not in item


def test_a_sharp_turn_stays_a_corner():
    a = [[x, 0.0] for x in np.linspace(0, 100, 40)]
    b = [[100 - x * 0.5, x] for x in np.linspace(0, 100, 40)][1:]
    item = ink_item(a + b, "s", width=None, tolerance=0.5, pen=False)
    sp = parse_path(item["path"])[0]
    nodes = sp.nodes()
    corner = min(nodes, key=lambda p: math.dist(p, (100, 0)))
    assert math.dist(corner, (100, 0)) < 0.6
    assert "width" not in item


def test_pressure_gives_the_width_profile():
    n = 80
    samples = [[5 * k, 0, 0.1 + 0.9 * k / (n - 1), 0, 0] for k in range(n)]
    wp = np.array(ink_item(samples, "s", width=12, tolerance=0.5)["width_profile"])
    u = np.linspace(0, 1, n)
    expected = np.clip((0.1 + 0.9 * u) / 0.5, 0.05, 2)
    assert np.max(np.abs(np.interp(u, wp[:, 0], wp[:, 1]) - expected)) <= 0.03 + 1e-9
    assert np.all(np.diff(wp[:, 0]) > 0)


def test_tilt_gives_the_shear_profile():
    # a straight stroke along +x: the normal is +y; a pen leaning 45° toward +x
    # (along the path) shears the arrow by 75° (the limit), leaning toward +y by 0°
    along = [[4 * k, 0, 0.5, 45, 0] for k in range(50)]
    sp = np.array(ink_item(along, "s", width=12, tolerance=0.5)["shear_profile"])
    assert np.allclose(np.abs(sp[:, 1]), 75, atol=0.5)
    across = [[4 * k, 0, 0.5, 0, 45] for k in range(50)]
    assert "shear_profile" not in ink_item(across, "s", width=12, tolerance=0.5)
    # half way (azimuth 30° from the normal), leaning 45°: a 30° shear
    tx, ty = math.degrees(math.atan(math.sin(math.radians(30)))), math.degrees(
        math.atan(math.cos(math.radians(30))))
    mid = [[4 * k, 0, 0.5, tx, ty] for k in range(50)]
    sp = np.array(ink_item(mid, "s", width=12, tolerance=0.5)["shear_profile"])
    lean = math.degrees(math.atan(math.hypot(math.tan(math.radians(tx)),
                                             math.tan(math.radians(ty)))))
    assert np.allclose(sp[:, 1], 30 * min(1, lean / 45), atol=1.0)


@given(st.lists(st.floats(-5, 5), min_size=2, max_size=60))
def test_simplify_stays_within_tolerance(values):
    v = np.array(values)
    u = np.linspace(0, 1, len(v))
    out = np.array(simplify(u, v, 0.1))
    assert out[0, 0] == 0 and out[-1, 0] == 1 and np.all(np.diff(out[:, 0]) > 0)
    assert np.max(np.abs(np.interp(u, out[:, 0], out[:, 1]) - v)) <= 0.1 + 2e-3


@pytest.mark.parametrize("samples", [[], [[0, 0]], [[0, 0], [float("nan"), 1]],
                                     [[0, 0], [1e9, 0]], "xy", [[0, 0], [0, 0]],
                                     [[0, 0, 0.5, 0, 0, 9], [1, 1]]])
def test_bad_samples_raise_input_error(samples):
    with pytest.raises(InputError):
        ink_item(samples, "s", width=5, tolerance=1.0)


def test_snapped_start_is_kept_exactly():
    samples = [[12.345, 67.891]] + [[12.345 + 3 * k, 67.891 + k] for k in range(1, 30)]
    item = ink_item(samples, "s", width=5, tolerance=1.0, pen=False)
    assert np.allclose(parse_path(item["path"])[0].start, (12.35, 67.89), atol=0.006)
    assert Point(parse_path(item["path"])[0].nodes()[-1]).distance(Point(samples[-1])) < 0.01
