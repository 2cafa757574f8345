"""Test-wide settings.

Hypothesis runs derandomized by default so that a CI run is reproducible;
explore new examples locally with ``pytest --hypothesis-profile=explore`` (or
``--hypothesis-seed=N``).
"""

from hypothesis import settings

settings.register_profile("repeatable", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("repeatable")
