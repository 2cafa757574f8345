"""The fuzzer (issue: reliability under hostile input): documents and SVGs built from the
schema and mutations of the shipped examples must end in valid output or a clean
refusal — never a crash, hang, numpy warning or invalid output.

``make test`` runs a bounded, derandomized number of cases; run long campaigns with
``pytest tests/fuzz --hypothesis-profile=explore`` (more examples, new seeds) or
``python -m tests.fuzz.campaign N`` (command-line cases in child processes).
"""

from __future__ import annotations

import random
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.fuzz.guard import FAILURES, render_document, render_svg_stroke, run_case
from tests.fuzz.mutate import (
    EXAMPLES,
    example_documents,
    example_svgs,
    load_example,
    mutate_document,
    mutate_svg,
)
from tests.fuzz.strategies import documents, svg_definitions

EXPLORE = settings.get_current_profile_name() == "explore"
#: Cases per fuzz test: small in ``make test``, large when exploring.
CASES = 2000 if EXPLORE else 25
FUZZ = settings(max_examples=CASES, deadline=None, database=None,
                suppress_health_check=list(HealthCheck))
FORMATS = st.sampled_from([".svg", ".svg", ".json", ".png"])


def _check(outcome: str, detail: str) -> None:
    assert outcome not in FAILURES, f"{outcome}: {detail}"


@FUZZ
@given(doc=documents(), fmt=FORMATS)
def test_schema_documents(doc, fmt):
    _check(*run_case(render_document(doc, fmt), fmt))


@FUZZ
@given(source=st.sampled_from(example_documents()), rng=st.randoms(use_true_random=False),
       count=st.integers(1, 4), fmt=FORMATS)
def test_mutated_examples(source, rng, count, fmt):
    doc = mutate_document(load_example(source), rng, count)
    _check(*run_case(render_document(doc, fmt, base_dir=source.parent), fmt))


@FUZZ
@given(text=st.one_of(svg_definitions(),
                      st.builds(lambda p, r: mutate_svg(p.read_text(), r),
                                st.sampled_from(example_svgs()),
                                st.randoms(use_true_random=False))))
def test_svg_definitions(text):
    with tempfile.TemporaryDirectory() as tmp:
        _check(*run_case(render_svg_stroke(text, Path(tmp)), ".svg"))


@pytest.mark.parametrize("seed", range(3))
def test_the_guard_tells_refusals_from_crashes(seed):
    """The classification itself: a known refusal, a valid render, a crash."""
    doc = load_example(EXAMPLES / "joints.json")
    assert run_case(render_document(doc), ".svg")[0] == "valid"
    bad = mutate_document(doc, random.Random(seed), 0)
    bad["canvas"]["width"] = 1e308
    assert run_case(render_document(bad), ".svg")[0] == "refused"
    assert run_case(lambda: 1 / 0, ".svg")[0] == "crash"
    assert run_case(lambda: b"<svg width='inf'/>", ".svg")[0] == "bad output"


def test_the_isolated_runner_records_crashes_hangs_and_blowups():
    """What the in-process guard cannot stop: a signal, a hang in a loop SIGALRM cannot
    break in time, an allocation past the worker's address space; each recorded, and
    the next case runs in a fresh worker."""
    from tests.fuzz.isolated import Runner

    doc = load_example(EXAMPLES / "joints.json")
    with Runner(cpu=2.0, wall=60.0) as runner:
        assert runner.run("test-crash", (), ".svg") == ("crash", "the worker died: killed by "
                                                                 "SIGABRT")
        assert runner.run("test-hang", (), ".svg")[0] == "hang"
        assert runner.run("test-memory", (), ".svg")[0] == "crash"
        assert runner.run("document", (doc, ".svg", None), ".svg") == ("valid", "")


def test_a_short_isolated_campaign(capsys):
    """A few cases of every kind through the campaign itself (fixed seed)."""
    from tests.fuzz.campaign import main

    assert main(["15", "1", "schema,mutated,svg,svgdef,png"]) == 0, capsys.readouterr().out
    assert "15 cases (seed 1)" in capsys.readouterr().out
