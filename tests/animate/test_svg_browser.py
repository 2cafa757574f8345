"""Animated SVG played by a browser (Chromium's SMIL engine, an independent player):
paused at t = k/fps it shows frame k."""

import shutil

import imageio.v3 as iio
import numpy as np
import pytest

from skeletal.animate.render import animate
from skeletal.animate.timeline import document_at
from skeletal.animate.writers import rgb_frame
from skeletal.api import load, render_bytes

FPS = 10


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    executable = shutil.which("chromium") or shutil.which("chromium-browser")
    assert executable, "Chromium is needed (make system-deps installs it)"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=["--no-sandbox"])
        yield b
        b.close()


def _played(browser, svg: str, canvas: dict, times) -> list[np.ndarray]:
    page = browser.new_page(viewport={"width": canvas["width"], "height": canvas["height"]})
    body = svg.split("?>", 1)[1]
    page.set_content(f"<html><body style='margin:0'>{body}</body></html>")
    shots = []
    for t in times:
        page.evaluate("t => { const s = document.querySelector('svg'); s.pauseAnimations();"
                      " s.setCurrentTime(t); }", t)
        shots.append(iio.imread(page.screenshot(), extension=".png")[:, :, :3])
    page.close()
    return shots


@pytest.mark.parametrize("switching", [False, True], ids=["morph", "switch"])
def test_browser_shows_frame_k_at_k_over_fps(doc, tmp_path, browser, switching):
    if switching:  # a back face that comes and goes: frames are switched, not morphed
        doc["strokes"]["bar"]["flesh"].append(
            {"type": "polygon", "points": [[40, -5], [60, -5], [60, 5], [40, 5]],
             "fill": "#f4b400", "backface": "hide"})
        doc["items"][0]["animate"]["width"] = [[0, 10], [1, -12]]
    out = tmp_path / "anim.svg"
    animate(doc, out)
    frames = [rgb_frame(render_bytes(load(document_at(doc, k / FPS)), ".png"))
              for k in range(10)]
    ks = (0, 3, 7, 9)
    for k, shot in zip(ks, _played(browser, out.read_text(), doc["canvas"],
                                   [k / FPS for k in ks]), strict=True):
        errors = [np.abs(shot.astype(float) - f).mean() / 255 for f in frames]
        assert errors[k] <= 2 / 255, (k, errors[k])
        assert int(np.argmin(errors)) == k
