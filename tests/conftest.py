"""Test-wide settings.

Hypothesis runs derandomized by default so that a CI run is reproducible;
explore new examples locally with ``pytest --hypothesis-profile=explore`` (or
``--hypothesis-seed=N``). Neither profile has a deadline: an example's wall-clock
time says nothing about correctness and fails at random on a loaded machine.
"""

from hypothesis import settings

settings.register_profile("repeatable", derandomize=True, deadline=None)
settings.register_profile("explore", derandomize=False, deadline=None)
settings.load_profile("repeatable")
