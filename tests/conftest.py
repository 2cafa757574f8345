"""Test-wide settings.

Hypothesis runs derandomized by default so that a CI run is reproducible;
explore new examples locally with ``pytest --hypothesis-profile=explore`` (or
``--hypothesis-seed=N``). Neither profile has a deadline: an example's wall-clock
time says nothing about correctness and fails at random on a loaded machine.

A parallel run (``pytest -n N``, as ``make test`` runs it) first fills numba's cache
with the common compiled loops, one process per group (:mod:`tests.warm_cache`), so
that the workers load them instead of each compiling them; ``SKELETAL_WARM_CACHE=0``
skips that.
"""

import importlib.util
import os
import sys

from hypothesis import settings

from tests import compile_report, warm_cache

settings.register_profile("repeatable", derandomize=True, deadline=None)
settings.register_profile("explore", derandomize=False, deadline=None)
settings.load_profile("repeatable")


def pytest_configure(config):
    compile_report.start()
    if _parallel_controller(config) and os.environ.get("SKELETAL_WARM_CACHE") != "0" \
            and importlib.util.find_spec("numba") is not None:
        seconds = warm_cache.warm_all()
        print(f"numba's cache filled for the workers in {seconds:.0f} s", file=sys.stderr)


def _parallel_controller(config) -> bool:
    """Whether this process hands tests to two or more pytest-xdist workers."""
    workers = getattr(config.option, "numprocesses", None)
    return (not hasattr(config, "workerinput") and isinstance(workers, int) and workers > 1
            and getattr(config.option, "dist", "no") != "no")


def pytest_runtest_setup(item):
    compile_report.current_test(item.nodeid)


def pytest_sessionfinish(session):
    compile_report.finish()
