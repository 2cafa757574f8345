"""Re-applying a stroke along a changed path reuses its prepared (flattened) flesh."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skeletal.deform.apply import apply
from skeletal.deform.evaluation import STORE_LIMITS, Cache, Evaluation
from skeletal.geometry.path import Subpath
from skeletal.geometry.svgpath import parse_path
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.stroke import Anchor


def _stroke():
    d = "M0 -8 C30 -14 70 -2 100 -8 L100 8 C70 14 30 2 0 8 Z"
    return Stroke.create([[0, 0], [100, 0]], [PathShape(parse_path(d), Style(fill="#000"))],
                         thickness=16.0)


def test_dragging_the_path_end_hits_the_flesh_cache():
    stroke, ev = _stroke(), Evaluation()
    misses = []
    for k in range(12):  # the end point dragged a little each frame
        path = Subpath.polyline([[0, 0], [80, 20], [150 + 0.7 * k, 40 - 0.3 * k]])
        apply(Application(stroke, path, width=16.0), ev)
        misses.append(ev.cache.misses)
    # a few tolerance steps, not one preparation per frame
    assert len(ev.cache.store("prepared")) <= 3
    # prepared + its flattening; and every new path framed once
    assert len(ev.cache.store("bend_path")) == 12
    assert misses[-1] - 12 <= 2 * len(ev.cache.store("prepared"))


def test_cached_flesh_keeps_the_output_within_tolerance():
    stroke = _stroke()
    path = Subpath.polyline([[0, 0], [80, 20], [151.3, 39.4]])
    tol = 0.05
    warm = Evaluation()
    apply(Application(stroke, Subpath.polyline([[0, 0], [80, 20], [150, 40]]), width=16.0,
                      tolerance=tol), warm)
    reused = apply(Application(stroke, path, width=16.0, tolerance=tol), warm)
    fine = apply(Application(stroke, path, width=16.0, tolerance=tol / 20))
    # every vertex of the reused result lies within the tolerance of the fine result's rings
    for r in range(reused.ring_count):
        a, b = reused.ring(r), fine.ring(r)
        seg0, seg1 = b, np.roll(b, -1, axis=0)
        d = seg1 - seg0
        t = np.clip(np.einsum("ijk,jk->ij", a[:, None, :] - seg0[None], d)
                    / np.maximum(np.einsum("jk,jk->j", d, d), 1e-300), 0, 1)
        near = seg0[None] + t[..., None] * d[None]
        assert np.min(np.hypot(*(a[:, None, :] - near).transpose(2, 0, 1)), axis=1).max() <= tol


def _arrow() -> Stroke:
    """A shaft bending freely and a rigid head anchored at the tip."""
    shaft = PathShape((Subpath.polyline([[0, 47], [330, 47], [330, 53], [0, 53]], True),))
    head = PathShape((Subpath.polyline([[400, 50], [326, 30], [336, 50], [326, 70]], True),),
                     Style(fill="gray"), "head")
    return Stroke.create([[0, 50], [400, 50]], [shaft, head], thickness=40,
                         anchors=[Anchor("head", (400.0, 50.0), rigid=True)])


def _same(a, b) -> bool:
    return (np.array_equal(a.coords, b.coords) and np.array_equal(a.ring_offsets, b.ring_offsets)
            and a.shapes == b.shapes)


APPLICATIONS = {  # (definition, application of it along a path)
    "plain": (_stroke, lambda s, path: Application(s, path, width=16.0)),
    "rigid head": (_arrow, lambda s, path: Application(s, path, width=20.0, joint="round")),
    "tiles": (_stroke, lambda s, path: Application(s, path, width=6.0, mode="tile")),
    "width profile": (_arrow, lambda s, path: Application(
        s, path, width=20.0, width_profile=[[0, 0.2], [0.5, 1.5], [1, 0.5]])),
}


@pytest.mark.parametrize("kind", APPLICATIONS)
@settings(max_examples=8)
@given(moves=st.lists(st.tuples(st.floats(-40, 40), st.floats(-40, 40)), min_size=2, max_size=4))
def test_results_with_the_cache_equal_fresh_ones(kind, moves):
    definition, make = APPLICATIONS[kind]
    stroke, kept = definition(), Evaluation()
    for dx, dy in moves:  # the middle node dragged about
        app = make(stroke, Subpath.polyline([[0, 0], [150 + dx, 60 + dy], [320, 10]]))
        assert _same(apply(app, kept), apply(app, Evaluation()))
    assert kept.cache.hits > 0


def test_an_edited_stroke_misses_and_draws_the_edit():
    stroke, ev = _arrow(), Evaluation()
    path = Subpath.polyline([[0, 0], [150, 60], [320, 10]])
    before = apply(Application(stroke, path, width=20.0), ev)
    assert _same(apply(Application(stroke, path, width=20.0), ev), before)
    misses = ev.cache.misses
    shaft = PathShape((Subpath.polyline([[0, 40], [330, 40], [330, 60], [0, 60]], True),))
    edited = replace(stroke, shapes=(shaft,) + stroke.shapes[1:])
    after = apply(Application(edited, path, width=20.0), ev)
    assert ev.cache.misses > misses
    assert _same(after, apply(Application(edited, path, width=20.0), Evaluation()))
    assert not np.array_equal(after.coords, before.coords)


def test_cache_is_bounded_and_drops_the_least_recently_used():
    cache = Cache({"s": 2})
    for k in "abc":
        cache.get("s", k, lambda k=k: k.upper())
        cache.get("s", "a", lambda: "A")  # "a" stays in use
    assert set(cache.store("s")) == {"a", "c"}
    assert (cache.hits, cache.misses) == (3, 3)
    own = cache.store("s")  # a store filled by its caller is trimmed when asked for again
    own.update({"d": 1, "e": 2})
    assert list(cache.store("s")) == ["d", "e"]
    ev = Evaluation()
    for k in range(STORE_LIMITS["prepared"] + 5):
        apply(Application(_stroke(), Subpath.polyline([[0, 0], [100, 3.0 * k]]), width=16.0), ev)
    assert len(ev.cache.store("prepared")) == STORE_LIMITS["prepared"]


def _document():
    import skeletal

    d = "M0 -8 C30 -14 70 -2 100 -8 L100 8 C70 14 30 2 0 8 Z"
    return skeletal.load({
        "skeletal": 1, "canvas": {"width": 300, "height": 100},
        "strokes": {"s": {"backbone": [[0, 0], [100, 0]], "thickness": 16,
                          "flesh": [{"type": "path", "d": d, "fill": "#000"}]}},
        "items": [{"type": "application", "stroke": "s", "path": "M0 0 L80 20 L150 40",
                   "width": 16}] * 2})


def test_a_document_drawn_again_reuses_its_prepared_flesh():
    doc = _document()
    first = doc.picture()
    cache = doc._evaluation.cache
    misses = cache.misses
    again = doc.picture()
    # nothing prepared, flattened or framed again
    assert cache.misses == misses and cache.hits > 0 and len(cache.store("bend_path")) == 2
    assert again == first  # exact equality
    assert doc.picture(0.01) != first and cache.misses > misses  # another tolerance: its own
    assert len(cache.store("prepared")) <= STORE_LIMITS["prepared"]
    misses = cache.misses
    fresh = doc.picture(evaluation=Evaluation())
    assert fresh == first and cache.misses == misses  # a given evaluation is used instead


def test_a_new_document_has_its_own_evaluation():
    from dataclasses import replace as copy

    doc = _document()
    doc.picture()
    other = copy(doc, title="x")
    assert other._evaluation is not doc._evaluation and len(other._evaluation.cache) == 0


def test_a_fresh_evaluation_reuses_the_definitions_prepared_flesh(monkeypatch):
    import skeletal.deform.apply as apply_module

    stroke = _stroke()
    path = Subpath.polyline([[0, 0], [80, 20], [150, 40]])
    first = apply(Application(stroke, path, width=16.0), Evaluation())
    flattened = []
    real = apply_module.flesh_picture
    monkeypatch.setattr(apply_module, "flesh_picture",
                        lambda *a, **k: flattened.append(a[0]) or real(*a, **k))
    again = apply(Application(stroke, path, width=16.0), Evaluation())
    assert flattened == [] and _same(again, first)
    # a new definition (an edit) is flattened anew, and so is another tolerance
    edited = replace(stroke, shapes=stroke.shapes)
    apply(Application(edited, path, width=16.0), Evaluation())
    apply(Application(stroke, path, width=16.0, tolerance=0.01), Evaluation())
    assert flattened == [edited, stroke]


def test_definitions_keep_a_few_tolerances_and_go_with_the_definition():
    import gc

    from skeletal.deform import prepared

    stroke = _stroke()
    path = Subpath.polyline([[0, 0], [80, 20], [150, 40]])
    for k in range(prepared.PER_DEFINITION + 3):
        apply(Application(stroke, path, width=16.0, tolerance=0.05 * 2.0 ** -k))
    assert len(prepared._SHARED[stroke]) == prepared.PER_DEFINITION
    gc.collect()
    before = len(prepared._SHARED)
    del stroke
    gc.collect()
    assert len(prepared._SHARED) == before - 1


def test_flesh_applying_strokes_is_prepared_per_evaluation():
    from skeletal.deform import prepared
    from skeletal.model.shapes import ApplicationShape

    inner = _stroke()
    outer = Stroke.create([[0, 0], [100, 0]],
                          [ApplicationShape("inner", "M0 0 L100 0", {"width": 8.0})],
                          thickness=16.0, scope={"inner": inner})
    apply(Application(outer, Subpath.polyline([[0, 0], [80, 20]]), width=16.0))
    assert outer not in prepared._SHARED
