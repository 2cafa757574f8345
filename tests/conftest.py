"""Test-wide settings.

Hypothesis runs derandomized by default so that a CI run is reproducible;
explore new examples locally with ``pytest --hypothesis-profile=explore`` (or
``--hypothesis-seed=N``). Neither profile has a deadline: an example's wall-clock
time says nothing about correctness and fails at random on a loaded machine.
"""

from hypothesis import settings

from tests import compile_report

settings.register_profile("repeatable", derandomize=True, deadline=None)
settings.register_profile("explore", derandomize=False, deadline=None)
settings.load_profile("repeatable")


def pytest_configure(config):
    compile_report.start()


def pytest_runtest_setup(item):
    compile_report.current_test(item.nodeid)


def pytest_sessionfinish(session):
    compile_report.finish()
