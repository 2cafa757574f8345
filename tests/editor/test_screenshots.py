"""A gallery illustration opened in the editor: every item drawn without error,
the same number of shapes as the CLI draws; a stroke made and drawn; with
``SKELETAL_EDITOR_SCREENSHOTS=DIR`` the documentation's screenshots are saved there."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from tests.editor.conftest import read_doc, wait_for
from tests.editor.drive import Input, wave
from tests.editor.test_files import ARROW

GALLERY = Path(__file__).resolve().parents[2] / "examples" / "gallery"
SHOTS = os.environ.get("SKELETAL_EDITOR_SCREENSHOTS")


def screenshot_page(browser, server, items):
    """A page of ``server`` at the documentation's size (1440 × 860 CSS pixels, scale 1),
    once its thumbnails are drawn and its item count satisfies ``items`` (e.g. "> 0")."""
    page = browser.new_context(viewport={"width": 1440, "height": 860},
                               device_scale_factor=1).new_page()
    page.goto(server.url)
    page.wait_for_function("() => [...document.images].every(i => i.complete) && "
                           f"document.querySelectorAll('#items [data-item]').length {items}")
    return page


def test_gallery_illustration_in_the_editor(browser, start_server, tmp_path):
    doc = tmp_path / "illustration.json"
    shutil.copy(GALLERY / "fig18_illustration.json", doc)
    before = doc.read_bytes()
    page = screenshot_page(browser, start_server(doc), "> 0")
    errors = page.eval_on_selector_all("#items [data-error]",
                                       "els => els.map(e => e.dataset.error)")
    assert errors == []
    cli = subprocess.run([sys.executable, "-m", "skeletal", "render", str(doc), "-o",
                          str(tmp_path / "out.svg")], check=True)
    assert cli.returncode == 0
    shown = page.locator("#items path").count()
    written = (tmp_path / "out.svg").read_text().count("<path")
    assert shown == written
    if SHOTS:
        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(SHOTS) / "editor.png"))
    # select an application: its nodes, handles and width arrow, and the inspector
    page.click("[data-testid='tool:select']")
    index = page.evaluate("""() => window.editor.state.items.findIndex(
        it => it.type === 'application' && typeof it.path === 'string')""")
    page.evaluate("i => window.editor.select([i])", index)
    page.wait_for_selector("[data-testid=width-arrow]")
    if SHOTS:
        page.screenshot(path=str(Path(SHOTS) / "select.png"))
    # a pen stroke drawn with pressure, shown while drawing
    page.click("[data-testid='tool:pen']")
    page.click("[data-testid='stroke:library:calligraphic-nib']")
    pen = Input(page)
    samples = wave(330, 330, 240, 18, n=40, pressure=(0.2, 0.9), tilt=(30, 10))
    pen._event("mousePressed", *samples[0][:2], force=samples[0][2])
    for x, y, f, tx, ty in samples[1:-1]:
        pen._event("mouseMoved", x, y, force=f, tilt=(tx, ty))
    page.wait_for_selector("[data-testid=preview] path")
    if SHOTS:
        page.screenshot(path=str(Path(SHOTS) / "pen.png"))
    count = page.evaluate("() => window.editor.state.items.length")
    pen._event("mouseReleased", *samples[-1][:2], force=0, buttons=0)
    page.wait_for_function("n => window.editor.state.items.length === n + 1", arg=count)
    assert doc.read_bytes() != before
    page.context.close()


def _shot(page, name):
    if SHOTS:
        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(SHOTS) / name))


def test_make_stroke_panel_and_the_stroke_drawn(browser, start_server, tmp_path):
    doc = tmp_path / "arrow.json"
    doc.write_text(json.dumps(ARROW))
    page = screenshot_page(browser, start_server(doc), "=== 3")
    page.click("[data-testid='tool:select']")
    page.keyboard.press("Control+a")
    page.click("[data-testid=make-stroke]")
    page.fill("[data-testid='define:name']", "arrow")
    page.fill("[data-testid='define:backbone']", "20, 100, 300, 100")
    page.locator("[data-testid='define:backbone']").press("Tab")
    page.fill("[data-testid='define:thickness']", "30")
    page.locator("[data-testid='define:thickness']").press("Tab")
    page.select_option("[data-testid='define:anchor:1']", "end")
    page.check("[data-testid='define:rigid:1']")
    page.select_option("[data-testid='define:anchor:2']", "fraction")
    page.fill("[data-testid='define:fraction:2']", "0.25")
    page.locator("[data-testid='define:fraction:2']").press("Tab")
    assert page.locator("[data-testid='define:guide:thickness']").count() == 1
    _shot(page, "define.png")
    page.click("[data-testid='define:create']")
    wait_for(lambda: "arrow" in read_doc(doc)["strokes"])
    page.click("[data-testid='tool:pen']")
    pen = Input(page)
    for k, (y, amp) in enumerate(((40, 20), (150, -30))):
        pen.stroke(wave(30 + 20 * k, y, 330 - 40 * k, amp, n=40), pointer="mouse")
        wait_for(lambda k=k: len(read_doc(doc)["items"]) == k + 2)
    page.evaluate("() => window.editor.select([])")
    page.wait_for_function("() => document.querySelectorAll('#items [data-item]').length === 3")
    _shot(page, "defined.png")
    page.context.close()
