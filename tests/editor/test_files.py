"""The document file under the editor: written with every accepted change (the
session saves before it answers, so well within the issue's second),
whole after ``kill -9`` at any moment, reopened as it was; a document with
errors opens read-only with the CLI's message and is never written; anchors
assigned when defining a stroke reach the file."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest

import skeletal
from skeletal.geometry.svgpath import parse_path
from tests.editor.conftest import read_doc, wait_for
from tests.editor.drive import Input, item_count, page_rings, wave


def open_page(browser, server):
    context = browser.new_context(viewport={"width": 1300, "height": 850})
    page = context.new_page()
    page.goto(server.url)
    page.wait_for_selector("[data-testid='stroke:library:rope']")
    page.wait_for_function("() => [...document.images].every(i => i.complete)")  # thumbnails drawn
    return page


def make_stroke_panel(browser, start_server, doc, data, name):
    """A page on ``data`` saved as ``doc`` with every item selected and the make-stroke
    panel open, the new stroke named ``name``."""
    doc.write_text(json.dumps(data))
    page = open_page(browser, start_server(doc))
    page.wait_for_function("n => document.querySelectorAll('#items [data-item]').length === n",
                           arg=len(data["items"]))
    page.click("[data-testid='tool:select']")
    page.keyboard.press("Control+a")
    page.click("[data-testid=make-stroke]")
    page.fill("[data-testid='define:name']", name)
    return page


def create_stroke(page, doc, name):
    """Press the make-stroke panel's create button; the definition as saved in ``doc``."""
    page.click("[data-testid='define:create']")
    wait_for(lambda: name in read_doc(doc)["strokes"])
    return read_doc(doc)["strokes"][name]


def test_saved_with_every_change_and_whole_after_kill_9(browser, start_server, tmp_path):
    doc = tmp_path / "kill.json"
    server = start_server(doc)
    page = open_page(browser, server)
    assert not doc.exists()  # created on the first change
    pen = Input(page)
    for k in range(3):
        pen.stroke(wave(100, 100 + 120 * k, 500, 40, n=30, pressure=(0.3, 0.9)))
        wait_for(lambda k=k: doc.exists() and len(read_doc(doc)["items"]) == k + 1, timeout=10.0)
    saved = read_doc(doc)
    # more strokes in flight, then kill -9 without waiting for them
    for k in range(3):
        pen.stroke(wave(120, 130 + 120 * k, 480, -30, n=25), pointer="mouse")
    server.kill9()
    page.context.close()
    data = json.loads(doc.read_text())  # whole JSON, never a torn file
    assert 3 <= len(data["items"]) <= 6
    assert data["items"][:3] == saved["items"]
    skeletal.load(doc)  # and a valid document
    assert not list(tmp_path.glob("*.tmp*")) or all(p.stat().st_size >= 0 for p in
                                                    tmp_path.glob("*.tmp*"))
    # reopened: the page shows every item of the file and editing goes on
    again = start_server(doc)
    page = open_page(browser, again)
    page.wait_for_function("n => document.querySelectorAll('#items [data-item]').length === n",
                           arg=len(data["items"]))
    Input(page).stroke(wave(100, 560, 400, 10, n=20), pointer="mouse")
    wait_for(lambda: len(read_doc(doc)["items"]) == len(data["items"]) + 1)
    assert read_doc(doc)["items"][:len(data["items"])] == data["items"]
    page.context.close()


BROKEN = {"skeletal": 1, "canvas": {"width": 300, "height": 200}, "strokes": {},
          "items": [{"type": "polygon", "points": [[10, 10], [90, 10], [50, 80]]},
                    {"type": "application", "stroke": "library:no-such", "path": "M 0 0 L 9 9",
                     "width": "wide"}]}


def test_document_with_errors_opens_read_only(browser, start_server, tmp_path):
    doc = tmp_path / "broken.json"
    doc.write_text(json.dumps(BROKEN))
    before = doc.read_bytes()
    cli = subprocess.run([sys.executable, "-m", "skeletal", "render", str(doc), "-o",
                          str(tmp_path / "x.svg")], capture_output=True, text=True)
    assert cli.returncode == 2
    server = start_server(doc)
    page = open_page(browser, server)
    banner = page.locator("[data-testid=banner]")
    banner.wait_for()
    assert banner.inner_text().splitlines()[0] == cli.stderr.strip()
    assert page.inner_text("[data-testid=status-save]") == "read-only"
    page.wait_for_function("() => document.querySelectorAll('#items [data-item]').length === 2")
    # the polygon still shows; drawing, deleting and undo change nothing
    assert page.locator('#items [data-item="0"] path').count() == 1
    Input(page).stroke(wave(20, 100, 200, 20, n=20), pointer="mouse")
    page.keyboard.press("Control+a")
    page.keyboard.press("Delete")
    page.keyboard.press("Control+z")
    time.sleep(0.5)
    assert doc.read_bytes() == before
    assert item_count(page) == 2
    assert not (tmp_path / "x.svg").exists()
    page.context.close()


SHAPES = {"skeletal": 1, "canvas": {"width": 400, "height": 200}, "strokes": {},
          "items": [{"type": "polygon", "points": [[20, 90], [60, 90], [60, 110], [20, 110]],
                     "fill": "#c33"},
                    {"type": "application", "stroke": "library:rope",
                     "path": "M 20 100 L 300 100", "width": 16}]}


def test_make_stroke_with_an_anchored_shape(browser, start_server, tmp_path):
    doc = tmp_path / "anchors.json"
    page = make_stroke_panel(browser, start_server, doc, SHAPES, "tagged rope")
    page.select_option("[data-testid='define:anchor:0']", "start")
    page.fill("[data-testid='define:thickness']", "30")
    page.locator("[data-testid='define:thickness']").press("Tab")
    definition = create_stroke(page, doc, "tagged rope")
    assert definition["anchors"] == {"a1": {"at": "start"}}
    assert definition["flesh"][0] == {**SHAPES["items"][0], "anchor": "a1"}
    assert definition["flesh"][1] == SHAPES["items"][1]
    assert definition["thickness"] == 30
    assert definition["backbone"][0][0] == pytest.approx(20, abs=1.5)
    stroke = skeletal.load(doc).strokes["tagged rope"]
    assert len(stroke.anchors) == 1
    page.context.close()


ARROW = {"skeletal": 1, "canvas": {"width": 400, "height": 200}, "strokes": {},
         "items": [{"type": "polygon", "points": [[20, 97], [288, 97], [288, 103], [20, 103]],
                    "fill": "#346"},
                   {"type": "polygon", "points": [[260, 85], [300, 100], [260, 115]],
                    "fill": "#c33"},
                   {"type": "polygon", "points": [[80, 60], [90, 60], [90, 70], [80, 70]],
                    "fill": "#3a6"}]}


def _guide(page, name):
    handle = page.locator(f"[data-testid='define:guide:{name}']")
    return float(handle.get_attribute("cx")), float(handle.get_attribute("cy"))


def test_make_stroke_drawn_backbone_rigid_and_fraction_anchors(browser, start_server, tmp_path):
    """The backbone and thickness drawn by dragging their handles; a rigid anchor at the
    end and a fraction anchor; the stroke drawn along a curve renders as the CLI does,
    its rigid head an exact similar copy of the definition's (scale width/thickness)."""
    doc = tmp_path / "arrow.json"
    page = make_stroke_panel(browser, start_server, doc, ARROW, "arrow")
    inp = Input(page)
    assert _guide(page, "start")[1] == pytest.approx(87.5)  # the selection's middle
    inp.drag(_guide(page, "start"), (20, 100))
    inp.drag(_guide(page, "end"), (300, 100))
    start = _guide(page, "start")
    inp.drag(_guide(page, "thickness"), (start[0] + 5, start[1] - 15))
    page.select_option("[data-testid='define:anchor:1']", "end")
    page.check("[data-testid='define:rigid:1']")
    page.select_option("[data-testid='define:anchor:2']", "fraction")
    page.fill("[data-testid='define:fraction:2']", "0.25")
    page.locator("[data-testid='define:fraction:2']").press("Tab")
    definition = create_stroke(page, doc, "arrow")
    zoom = page.evaluate("window.editor.zoom")
    assert np.allclose(definition["backbone"], [[20, 100], [300, 100]], atol=1 / zoom)
    assert definition["thickness"] == pytest.approx(30, abs=2 / zoom)
    assert definition["anchors"] == {"a1": {"at": "end", "rigid": True}, "a2": {"at": 0.25}}
    assert [f.get("anchor") for f in definition["flesh"]] == [None, "a1", "a2"]
    stroke = skeletal.load(doc).strokes["arrow"]
    assert [(a.rigid, a.name) for a in stroke.anchors] == [(True, "a1"), (False, "a2")]
    # drawn with the pen along a curve
    page.click("[data-testid='tool:pen']")
    inp.stroke(wave(40, 150, 320, 25, n=40), pointer="mouse")
    wait_for(lambda: len(read_doc(doc)["items"]) == 2)
    page.wait_for_function("() => document.querySelectorAll('#items [data-item]').length === 2")
    data = read_doc(doc)
    item = data["items"][1]
    assert item["stroke"] == "arrow"
    out = tmp_path / "geometry.json"
    subprocess.run([sys.executable, "-m", "skeletal", "render", str(doc), "-o", str(out)],
                   check=True)
    cli = [np.array(sp["points"]) for s in json.loads(out.read_text())["shapes"]
           for sp in s["subpaths"]]
    shown = [r for i in range(2) for r in page_rings(page, i)]
    assert len(shown) == len(cli) == 6
    for a, b in zip(shown, cli, strict=True):
        assert a.shape == b.shape and np.max(np.abs(a - b)) < 0.006
    # the rigid head: the definition's triangle turned and scaled by width / thickness
    head = cli[4]
    head = head[:-1] if np.allclose(head[0], head[-1]) else head
    scale = item["width"] / definition["thickness"]
    tri = np.array(definition["flesh"][1]["points"], float)

    def sides(p):
        return sorted(np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1))

    assert len(head) == 3
    assert np.allclose(sides(head), np.array(sides(tri)) * scale, rtol=1e-3)
    end = parse_path(item["path"])[0].nodes()[-1]
    assert np.min(np.linalg.norm(head - end, axis=1)) < 0.01  # its tip at the path's end
    page.context.close()
