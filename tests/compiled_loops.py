"""A fixture factory running a module's tests through its numpy loop and its compiled one."""

from __future__ import annotations

import pytest


def numpy_and_compiled(*modules, autouse=True):
    """A fixture (autouse unless told), parametrised ``"numpy"``/``"compiled"``, that moves
    every module's thresholds (``JIT_MIN_*``) so every call takes that path (compiled:
    skipped without numba; numpy: its ``_compiled()`` gives nothing, since
    :func:`skeletal.compiled.use_compiled` picks the compiled loop whenever numba is loaded)."""

    @pytest.fixture(autouse=autouse, params=["numpy", "compiled"])
    def loop(request, monkeypatch):
        for module in modules:
            names = [name for name in vars(module) if name.startswith("JIT_MIN_")]
            assert names, f"{module.__name__} has no JIT_MIN_* threshold"
            if request.param == "compiled":
                pytest.importorskip("numba")
                for name in names:
                    monkeypatch.setattr(module, name, 1)
                assert module._compiled() is not None
            else:
                for name in names:
                    monkeypatch.setattr(module, name, 2**62)
                monkeypatch.setattr(module, "_compiled", lambda: None)
        return request.param

    return loop
