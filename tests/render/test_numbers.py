"""Bulk number formatting agrees with Python's fixed-point formatting, number for number,
in numpy and through the compiled writer."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tests.compiled_loops import numpy_and_compiled

from skeletal.render import numbers
from skeletal.render.numbers import decimals_for, format_numbers, strip_number

#: Every test runs with the numpy writer and with the compiled one (if installed).
writer = numpy_and_compiled(numbers)


def _python(values, decimals):
    """The rule written plainly: round, format with fixed decimals, strip, compact join."""
    out, prev = [], ""
    for x in (np.round(np.asarray(values, float), decimals) + 0.0).tolist():
        s = strip_number(f"{x:.{decimals}f}")
        if out and not (s[0] == "-" or (s[0] == "." and "." in prev)):
            out.append(" ")
        out.append(s)
        prev = s
    return "".join(out)


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.floats(-1e7, 1e7, allow_nan=False), min_size=1, max_size=60),
       st.integers(0, 12))
def test_agrees_with_python_formatting(values, decimals):
    assert format_numbers(values, decimals) == _python(values, decimals)


@pytest.mark.parametrize("decimals", range(13))
def test_ties_zeros_and_signs(decimals):
    unit = 10.0 ** -decimals
    k = np.arange(-2000, 2001)
    values = np.concatenate([k * unit, (k + 0.5) * unit, (k - 0.5) * unit, [0.0, -0.0, 1e-30,
                             -1e-30, 0.5, -0.5, 999.9995, -999.9995, 1e15 * unit]])
    assert format_numbers(values, decimals) == _python(values, decimals)


def test_huge_values_use_python_formatting():
    values = [1e20, -3.5e18, 1.25]
    assert format_numbers(values, 3) == _python(values, 3)


def test_prefix_and_suffix_bytes_replace_separators():
    v = [1.0, 2.5, -3.0, 0.25, 4.0, 5.0]
    pre = np.array([ord("M"), 0, ord("L"), 0, ord("M"), 0], np.uint8)
    suf = np.array([0, 0, 0, ord("Z"), 0, ord("Z")], np.uint8)
    assert format_numbers(v, 3, pre, suf) == "M1 2.5L-3 .25ZM4 5Z"


def test_decimals_keep_rounding_within_a_tenth_of_the_tolerance():
    for tol in (1e-6, 1e-3, 0.05, 0.3, 1.0, 100.0):
        d = decimals_for(tol)
        assert np.sqrt(2) / 2 * 10.0 ** -d <= tol / 10 or d == 0


def test_compiled_and_numpy_writers_agree_on_a_large_call(monkeypatch):
    pytest.importorskip("numba")
    rng = np.random.default_rng(3)
    v = np.concatenate([rng.uniform(-1000, 1000, 30_000), np.round(rng.uniform(-9, 9, 5000), 1),
                        rng.integers(-50, 50, 5000).astype(float), [0.0, -0.0, -1e-9]])
    pre = np.where(rng.random(len(v)) < 0.1, ord("L"), 0).astype(np.uint8)
    suf = np.where(rng.random(len(v)) < 0.05, ord("Z"), 0).astype(np.uint8)
    from skeletal.render.numbers_jit import write_numbers as write
    for d in (0, 1, 3, 6, 12):
        monkeypatch.setattr(numbers, "_compiled", lambda: write)
        compiled = format_numbers(v, d, pre, suf)
        monkeypatch.setattr(numbers, "_compiled", lambda: None)
        assert compiled == format_numbers(v, d, pre, suf)
