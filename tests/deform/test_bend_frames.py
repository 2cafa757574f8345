"""The compiled framing (:mod:`skeletal.deform.bend_frames_jit`) gives
:func:`skeletal.deform.bend.prepare`'s numpy doubles bit for bit, and the same errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skeletal.deform.bend as bend_module
from skeletal.deform.bend import prepare
from skeletal.errors import GeometryError

pytest.importorskip("numba")

_coord = st.sampled_from([0.0, -0.0, 1.0, -1.0, 2.5, 1e-13, 7.0, -3.0])


def _framed(compiled, *args):
    keep = bend_module._compiled
    if not compiled:
        bend_module._compiled = lambda: None
    saved = bend_module.JIT_MIN_VERTICES
    bend_module.JIT_MIN_VERTICES = 1
    try:
        return prepare(*args)
    except GeometryError as e:
        return str(e)
    finally:
        bend_module._compiled, bend_module.JIT_MIN_VERTICES = keep, saved


def _assert_same(a, b):
    if isinstance(a, str) or isinstance(b, str):
        assert a == b
        return
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert x.dtype == y.dtype and x.shape == y.shape, f.name
        assert x.tobytes() == y.tobytes(), f.name


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(_coord, _coord), min_size=1, max_size=12),
       st.lists(st.booleans(), min_size=12, max_size=12),
       st.sampled_from(["mitre", "bevel", "round"]), st.sampled_from([1.0, 1.5, 4.0]),
       st.sampled_from([None, ((1.0, 0.0), (0.0, 1.0)), ((0.6, 0.8), (np.nan, 1.0))]))
def test_compiled_framing_gives_numpys_doubles(pts, flags, joint, limit, ends):
    """Duplicates, cusps, collinear runs, zero-length paths and end tangents alike."""
    p = np.array(pts, dtype=np.float64).reshape(-1, 2)
    c = np.array(flags[:len(p)])
    for corner in (None, c):
        args = (p, corner, joint, limit, ends)
        _assert_same(_framed(True, *args), _framed(False, *args))


def test_compiled_framing_of_a_wavy_path():
    rng = np.random.default_rng(3)
    heading = np.cumsum(rng.uniform(-2.5, 2.5, 400))
    p = np.vstack([[0, 0], np.cumsum(np.column_stack([np.cos(heading), np.sin(heading)]), 0)])
    c = rng.random(len(p)) < 0.3
    for joint in ("mitre", "bevel", "round"):
        _assert_same(_framed(True, p, c, joint, 4.0, None), _framed(False, p, c, joint, 4.0, None))
