"""Hostile numeric parameters against the work budget (DESIGN §9): every case is
rendered or refused within the case's budget, its traced peak memory bounded by it.

The parameters that set how much work a document does — tolerance, width, shear,
mitre limit, stroke width, dash lengths, IFS points, expansion depth, PNG scale —
are drawn from drawing-sized ranges and from the extremes the format allows. The
peak is numpy's allocations as ``tracemalloc`` sees them (the compiled loops'
own arrays are not traced, so the loops are measured in their numpy twin by
:mod:`tests.reliability.test_refused_up_front`).
"""

from __future__ import annotations

import copy
import tracemalloc

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skeletal.limits import parse_limit
from tests.fuzz.guard import CASE_LIMIT, FAILURES, render_document, run_case
from tests.fuzz.mutate import EXAMPLES, load_example
from tests.fuzz.test_fuzz import EXPLORE

FUZZ = settings(max_examples=1000 if EXPLORE else 12, deadline=None, database=None,
                suppress_health_check=list(HealthCheck))
#: Traced peak allowed per byte of budget (the charges are estimates of the peak,
#: within a factor of it) plus what a case holds besides its charged work.
PEAK_FACTOR, PEAK_EXTRA = 2.0, 24 << 20


def _tiny_to_huge(lo: float, hi: float):
    return st.one_of(st.floats(lo, hi), st.sampled_from([lo, hi]))


BASE = {"skeletal": 1, "canvas": {"width": 200, "height": 100},
        "strokes": {"wave": {"backbone": [[0, 0], [100, 0]], "thickness": 10, "flesh": [
            {"type": "path", "fill": "#36c",
             "d": "M 0 -5 C 30 -20 70 10 100 -5 L 100 5 C 70 20 30 -10 0 5 Z"}]}},
        "items": [{"type": "application", "stroke": "wave",
                   "path": "M 10 50 C 60 -50 140 150 190 50 L 120 20"}]}


@st.composite
def hostile_documents(draw):
    doc = copy.deepcopy(BASE)
    app = doc["items"][0]
    app.update(draw(st.fixed_dictionaries({"tolerance": _tiny_to_huge(1e-9, 10.0)}, optional={
        "width": _tiny_to_huge(1e-9, 1e9),
        "shear": st.sampled_from([0.0, 60.0, 89.999999]),
        "joint": st.sampled_from(["mitre", "bevel", "round"]),
        "mitre_limit": _tiny_to_huge(1.0, 1e9),
        "style": st.sampled_from(["sausage", "ribbon"]),
        "method": st.sampled_from(["skeletal", "naive"]),
        "mode": st.just("tile"),
        "width_profile": st.just([[0, 0.3], [0.5, 1], [1, 0.2]]),
    })))
    if draw(st.booleans()):
        dash = draw(_tiny_to_huge(1e-9, 50.0))
        doc["items"].append({"type": "path", "d": "M 10 90 C 60 40 140 140 190 90",
                             "fill": "none", "stroke": "#000",
                             "stroke_width": draw(_tiny_to_huge(1e-9, 1e9)),
                             "stroke_linejoin": draw(st.sampled_from(["round", "miter"])),
                             "stroke_linecap": draw(st.sampled_from(["round", "butt"])),
                             "stroke_miterlimit": draw(_tiny_to_huge(1.0, 1e9)),
                             **({"stroke_dasharray": [dash, dash]} if draw(st.booleans())
                                else {})})
    return doc


def _peak_within_budget(work, fmt):
    tracemalloc.start()
    try:
        outcome, detail = run_case(work, fmt)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert outcome not in FAILURES, f"{outcome}: {detail}"
    bound = PEAK_FACTOR * parse_limit(CASE_LIMIT) + PEAK_EXTRA
    assert peak <= bound, f"{outcome} with a traced peak of {peak / 2**20:.0f} MB: {detail}"


@FUZZ
@given(doc=hostile_documents(), fmt=st.sampled_from([".svg", ".json", ".png"]))
def test_hostile_parameters_stay_within_the_budget(doc, fmt):
    _peak_within_budget(render_document(doc, fmt), fmt)


@FUZZ
@given(which=st.sampled_from(["ifs", "expand"]), size=st.integers(1, 60),
       tolerance=_tiny_to_huge(1e-9, 1.0))
def test_recursion_parameters_stay_within_the_budget(which, size, tolerance):
    if which == "ifs":
        doc = load_example(EXAMPLES / "circle_ifs.json")
        doc["strokes"]["circle"]["recursion"]["points"] = size * 200_000
    else:
        doc = load_example(EXAMPLES / "tree.json")
        doc["strokes"]["tree"]["recursion"]["depth"] = size
    for item in doc["items"]:
        if item.get("type") == "application":
            item["tolerance"] = tolerance
    _peak_within_budget(render_document(doc, ".svg", base_dir=EXAMPLES), ".svg")
