"""A gallery illustration opened in the editor: every item drawn without error,
the same number of shapes as the CLI draws; with ``SKELETAL_EDITOR_SCREENSHOTS=DIR``
the documentation's screenshots are saved there."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from tests.editor.drive import Input, wave

GALLERY = Path(__file__).resolve().parents[2] / "examples" / "gallery"
SHOTS = os.environ.get("SKELETAL_EDITOR_SCREENSHOTS")


def test_gallery_illustration_in_the_editor(browser, start_server, tmp_path):
    doc = tmp_path / "illustration.json"
    shutil.copy(GALLERY / "fig18_illustration.json", doc)
    before = doc.read_bytes()
    server = start_server(doc)
    context = browser.new_context(viewport={"width": 1440, "height": 860},
                                  device_scale_factor=1)
    page = context.new_page()
    page.goto(server.url)
    page.wait_for_function("() => [...document.images].every(i => i.complete) && "
                           "document.querySelectorAll('#items [data-item]').length > 0")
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
    context.close()
