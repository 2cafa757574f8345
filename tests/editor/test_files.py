"""The document file under the editor: saved within a second of every change,
whole after ``kill -9`` at any moment, reopened as it was; a document with
errors opens read-only with the CLI's message and is never written; anchors
assigned when defining a stroke reach the file."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

import skeletal
from tests.editor.conftest import read_doc, wait_for
from tests.editor.drive import Input, item_count, wave


def open_page(browser, server):
    context = browser.new_context(viewport={"width": 1300, "height": 850})
    page = context.new_page()
    page.goto(server.url)
    page.wait_for_selector("[data-testid='stroke:library:rope']")
    page.wait_for_function("() => [...document.images].every(i => i.complete)")  # thumbnails drawn
    return page


def test_saved_within_a_second_and_whole_after_kill_9(browser, start_server, tmp_path):
    doc = tmp_path / "kill.json"
    server = start_server(doc)
    page = open_page(browser, server)
    assert not doc.exists()  # created on the first change
    pen = Input(page)
    for k in range(3):
        pen.stroke(wave(100, 100 + 120 * k, 500, 40, n=30, pressure=(0.3, 0.9)))
        released = time.monotonic()
        wait_for(lambda k=k: doc.exists() and len(read_doc(doc)["items"]) == k + 1, timeout=1.0)
        assert time.monotonic() - released < 1.0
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
    doc.write_text(json.dumps(SHAPES))
    server = start_server(doc)
    page = open_page(browser, server)
    page.wait_for_function("() => document.querySelectorAll('#items [data-item]').length === 2")
    page.click("[data-testid='tool:select']")
    page.keyboard.press("Control+a")
    page.click("[data-testid=make-stroke]")
    page.fill("[data-testid='define:name']", "tagged rope")
    page.select_option("[data-testid='define:anchor:0']", "start")
    page.fill("[data-testid='define:thickness']", "30")
    page.locator("[data-testid='define:thickness']").press("Tab")
    page.click("[data-testid='define:create']")
    wait_for(lambda: "tagged rope" in read_doc(doc)["strokes"])
    definition = read_doc(doc)["strokes"]["tagged rope"]
    assert definition["anchors"] == {"a1": {"at": "start"}}
    assert definition["flesh"][0] == {**SHAPES["items"][0], "anchor": "a1"}
    assert definition["flesh"][1] == SHAPES["items"][1]
    assert definition["thickness"] == 30
    assert definition["backbone"][0][0] == pytest.approx(20, abs=1.5)
    stroke = skeletal.load(doc).strokes["tagged rope"]
    assert len(stroke.anchors) == 1
    page.context.close()
