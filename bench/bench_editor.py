"""Editor benchmark in a real browser: dragging a path node with live re-bending.

A document holds one application of a ~3,000-vertex curved flesh (three wavy
bands, as in bench_bend.py) along a path of 20 cubic Béziers and 10 corners.
``skeletal edit`` serves it; headless chromium (Playwright, CDP input) drags the
path's middle node in small steps. Each step is one round trip: the pointer
event on the page → WebSocket → the engine re-bends the item → the page
replaces the item's paths → the next animation frame. Its latency is measured
in the page from the pointer event's timestamp to that frame's callback.

The baseline is the same round trip with an empty update (the page asks for
the picture of a three-point polygon on each pointer event), so the difference
is the cost of bending and drawing the big stroke. Prints median and p95.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
STEPS = 60

HOOK = """mode => {
  const ed = window.editor;
  window.samples = [];
  let t0 = null;
  ed.svg.addEventListener('pointermove', (e) => {
    if (!(e.buttons & 1)) return;
    t0 = e.timeStamp;
    if (mode === 'baseline') ed.preview(null, {type: 'polygon', points: [[0, 0], [1, 0], [1, 1]]});
  }, true);
  window.engine = [];
  ed.on('preview', (header) => {
    const start = t0;
    window.engine.push(header.engine_ms);
    requestAnimationFrame(() => window.samples.push(performance.now() - start));
  });
}"""


def bands_definition() -> dict:
    """Three closed wavy bands, 1,000 vertices each (definition 0..100 × -10..10)."""
    x = np.linspace(0, 100, 500)
    flesh = []
    for k, y0 in enumerate((-6.0, 0.0, 6.0)):
        top = np.column_stack([x, y0 - 2 + 1.5 * np.sin(x / 4 + k)])
        bot = np.column_stack([x[::-1], y0 + 2 + 1.5 * np.sin(x[::-1] / 5 + k)])
        pts = np.round(np.vstack([top, bot]), 4).tolist()
        flesh.append({"type": "polygon", "points": pts, "fill": ["#c33", "#3a6", "#36c"][k]})
    return {"backbone": [[0, 0], [100, 0]], "thickness": 20, "flesh": flesh}


def path_20_beziers_10_corners() -> tuple[str, int]:
    """The bench_bend path, scaled into a 1,000 × 400 canvas; also the index of its middle node."""
    rng = np.random.default_rng(1)
    parts, x, s, oy = [], 0.0, 0.75, 200
    nodes = 0
    parts.append(f"M {40} {oy}")
    for i in range(20):
        x += 60
        y1, y2, y3 = rng.uniform(-60, 60, 3)
        parts.append(f"C {40 + s * (x - 40):.2f} {oy + s * y1:.2f} {40 + s * (x - 20):.2f} "
                     f"{oy + s * y2:.2f} {40 + s * x:.2f} {oy + s * y3:.2f}")
        nodes += 1
        if i % 2 == 1:
            parts.append(f"L {40 + s * (x + 10):.2f} {oy + s * (y3 + rng.choice([-40, 40])):.2f}")
            x += 10
            nodes += 1
    return " ".join(parts), nodes // 2


def node_point_index(page, node: int) -> int:
    """The index among the overlay's edit points of on-curve node ``node``."""
    return page.evaluate("""n => {
      const pts = [...document.querySelectorAll('#overlay [data-role=point]')];
      const nodes = pts.filter(e => e.tagName === 'rect');
      return Number(nodes[n].dataset.point);
    }""", node)


def run(mode: str, doc: Path) -> list[float]:
    proc = subprocess.Popen([sys.executable, "-m", "skeletal", "edit", str(doc), "--no-browser"],
                            stdout=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
            page = browser.new_page(viewport={"width": 1500, "height": 900})
            page.goto(url)
            page.wait_for_function("() => document.querySelectorAll('#items path').length >= 3")
            page.wait_for_function("() => [...document.images].every(i => i.complete)")
            page.click("[data-testid='tool:select']")
            page.evaluate("() => window.editor.select([0])")
            _, middle = path_20_beziers_10_corners()
            k = node_point_index(page, middle)
            node = page.locator(f"#overlay [data-point='{k}']")
            box = node.bounding_box()
            x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            page.evaluate(HOOK, mode)
            cdp = page.context.new_cdp_session(page)

            def mouse(kind, x, y, buttons=1):
                cdp.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y,
                                                      "button": "left", "buttons": buttons,
                                                      "clickCount": 1})

            if mode == "baseline":  # press on the empty page: the tool draws a marquee
                page_box = page.locator("#page").bounding_box()
                x, y = page_box["x"] + page_box["width"] - 60, page_box["y"] + 40
            mouse("mousePressed", x, y)
            for i in range(STEPS + 5):
                angle = i / 6.0
                mouse("mouseMoved", x + 30 * np.sin(angle), y + 20 * np.cos(angle))
                page.wait_for_function("n => window.samples.length > n", arg=i)
            mouse("mouseReleased", x, y, buttons=0)
            samples = page.evaluate("() => window.samples")[5:]  # the first ones warm up
            engine = page.evaluate("() => window.engine")[5:]
            browser.close()
    finally:
        proc.terminate()
        proc.wait(10)
    return samples, engine


def summary(samples: list[float]) -> str:
    a = np.array(samples)
    return (f"median {statistics.median(a):6.1f} ms   p95 {np.percentile(a, 95):6.1f} ms   "
            f"max {a.max():6.1f} ms   ({len(a)} round trips)")


def main() -> None:
    if not Path(CHROMIUM).exists():
        print("bench_editor: Debian's chromium is not installed (make system-deps)")
        return
    d, _ = path_20_beziers_10_corners()
    data = {"skeletal": 1, "canvas": {"width": 1000, "height": 400},
            "strokes": {"bands": bands_definition()},
            "items": [{"type": "application", "stroke": "bands", "path": d, "width": 24,
                       "joint": "round"}]}
    with tempfile.TemporaryDirectory() as folder:
        doc = Path(folder) / "bench.json"
        doc.write_text(json.dumps(data))
        os.environ.setdefault("PYTHONUNBUFFERED", "1")
        base, base_engine = run("baseline", doc)
        drag, drag_engine = run("drag", doc)
    print("Editor: drag a path node of a 3,000-vertex curved flesh along 20 Béziers + 10 "
          "corners; pointer event → picture on screen (next animation frame):")
    print(f"  baseline (empty update)  {summary(base)}")
    print(f"  node drag, re-bent       {summary(drag)}")
    print(f"  of which the engine      {summary(drag_engine)}  (baseline: "
          f"{statistics.median(base_engine):.2f} ms)")


if __name__ == "__main__":
    main()
