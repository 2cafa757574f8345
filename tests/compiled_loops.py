"""A fixture factory running a module's tests through its numpy loop and its compiled one."""

from __future__ import annotations

import pytest


def numpy_and_compiled(*modules, autouse=True):
    """A fixture, parametrised ``"numpy"``/``"compiled"`` (autouse unless told), that
    moves every module's ``JIT_MIN_NUMBERS`` so every call takes that path (compiled:
    skipped without numba)."""

    @pytest.fixture(autouse=autouse, params=["numpy", "compiled"])
    def loop(request, monkeypatch):
        if request.param == "compiled":
            pytest.importorskip("numba")
            for module in modules:
                monkeypatch.setattr(module, "JIT_MIN_NUMBERS", 1)
                assert module._compiled() is not None
        else:
            for module in modules:
                monkeypatch.setattr(module, "JIT_MIN_NUMBERS", 2**62)
        return request.param

    return loop
