"""The ``kernel`` fixture: a test that takes it runs once with the compiled (numba) bend
kernel for every call and once with ``SKELETAL_NO_JIT=1`` (the numpy kernel), in the
same process."""

from __future__ import annotations

import pytest

import skeletal.deform.kernel as kernel_module


@pytest.fixture(params=["numba", "numpy"])
def kernel(request, monkeypatch):
    kernel_module._compiled.cache_clear()
    if request.param == "numba":
        pytest.importorskip("numba")
        monkeypatch.delenv("SKELETAL_NO_JIT", raising=False)
        monkeypatch.setattr(kernel_module, "JIT_MIN_POINTS", 0)
        assert kernel_module._compiled() is not None
    else:
        monkeypatch.setenv("SKELETAL_NO_JIT", "1")
        assert kernel_module._compiled() is None
    yield request.param
    kernel_module._compiled.cache_clear()
