"""Editor benchmark in a real browser: dragging a path node with live re-bending.

A document holds one application of a ~3,000-vertex curved flesh (three wavy
bands, as in bench_bend.py) along a path of 20 cubic Béziers and 10 corners.
``skeletal edit`` serves it; headless chromium (Playwright, CDP input) drags the
path's middle node in small steps. Each step is one round trip: the pointer
event on the page (``pointerrawupdate``, where the page listens to it) →
WebSocket → the engine re-bends the item → the page replaces the item's path
data as the answer arrives → the next animation frame's style, layout and
paint. Its latency is measured in the page from the pointer event's timestamp
to the first task after that frame (rasterisation, on other threads, is not
included), and split into its stages. Each event is sent at a random time
within a frame interval after the previous step was shown, as a hand's input
is not in step with the display.

The baseline is the same round trip with an empty update (the page asks for
the picture of a three-point polygon on each pointer event), so the difference
is the cost of bending and drawing the big stroke. Both are measured twice: with
frames at a 60 Hz display's rate, and unthrottled (frames as soon as there is
something to draw), which leaves the work alone. Prints median and p95, and
table rows for docs/performance.md.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
#: Frames as soon as the page has drawn, not at the display's 60 Hz: what remains is
#: the work itself (the display adds up to a frame to it, a frame and a half with
#: the input's own alignment to frames).
UNTHROTTLED = ["--disable-frame-rate-limit", "--disable-gpu-vsync"]
STEPS = 60
#: A 60 Hz display's frame interval, seconds.
FRAME = 1 / 60

HOOK = """mode => {
  const ed = window.editor;
  window.samples = [];
  window.parts = [];
  let t0 = null, t1 = null, t2 = null;
  // the event the page asks for a re-bend on (raw input where the browser has it)
  const input = ed.tools.rawInput ? 'pointerrawupdate' : 'pointermove';
  ed.svg.addEventListener(input, (e) => {
    if (!(e.buttons & 1)) return;
    t0 = e.timeStamp;
    t1 = performance.now();
    if (mode === 'baseline') ed.preview(null, {type: 'polygon', points: [[0, 0], [1, 0], [1, 1]]});
  }, true);
  const receive = ed.socket.receive.bind(ed.socket);
  ed.socket.receive = (data) => { t2 = performance.now(); receive(data); };
  window.engine = [];
  window.engineCpu = [];
  window.wire = [];
  // the page draws a preview when it arrives and emits 'preview'; the next animation
  // frame shows it, and a message posted from that frame's callback is handled once
  // the frame's style, layout and paint are done
  const after = new MessageChannel();
  let drawn = null, handled = null, received = null, start = null, frame = null;
  after.port1.onmessage = () => {
    const painted = performance.now();
    window.samples.push(painted - start);
    window.parts.push([handled - start, received - handled, drawn - received, frame - drawn,
                       painted - frame]);
    if (window.waiting) window.waiting();
  };
  // resolves once there are more than n samples: the driver waits on this promise, not by
  // polling the page at every frame (which would draw frames a user's idle page does not)
  window.sampled = (n) => new Promise((resolve, reject) => {
    const check = () => { if (window.samples.length > n) { window.waiting = null; resolve(); } };
    window.waiting = check;
    check();
    setTimeout(() => reject(new Error(`no sample ${n} within 10 s`)), 10000);
  });
  ed.on('preview', (header) => {
    start = t0; handled = t1; received = t2; drawn = performance.now();
    window.engine.push(header.engine_ms);
    window.engineCpu.push(header.engine_cpu_ms);
    // the server's clock is the page's (one machine): page → server, in the server,
    // server → page
    const origin = performance.timeOrigin;
    window.wire.push([header.received_at - (origin + handled), header.sent_at - header.received_at,
                      origin + received - header.sent_at]);
    requestAnimationFrame(() => { frame = performance.now(); after.port2.postMessage(0); });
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


def run(mode: str, doc: Path, args: list[str]) -> dict[str, list]:
    proc = subprocess.Popen([sys.executable, "-m", "skeletal", "edit", str(doc), "--no-browser"],
                            stdout=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS + args, headless=True)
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
            rng = np.random.default_rng(7)
            for i in range(STEPS + 5):
                angle = i / 6.0
                # a hand's input is not in step with the page's frames: each event comes
                # at a random time within a frame interval after the last one was shown
                time.sleep(rng.uniform(0, FRAME))
                mouse("mouseMoved", x + 30 * np.sin(angle), y + 20 * np.cos(angle))
                page.evaluate("n => window.sampled(n)", i)
            mouse("mouseReleased", x, y, buttons=0)
            # the first ones warm up
            out = {k: page.evaluate(f"() => window.{k}")[5:] for k in ("samples", "engine",
                                                                        "engineCpu", "parts",
                                                                        "wire")}
            browser.close()
    finally:
        proc.terminate()
        proc.wait(10)
    return out


def summary(samples: list[float]) -> str:
    a = np.array(samples)
    return (f"median {statistics.median(a):6.1f} ms   p95 {np.percentile(a, 95):6.1f} ms   "
            f"max {a.max():6.1f} ms   ({len(a)} round trips)")


#: handler → answer, by the server's clock: the request's way to the server (the
#: page's send, chromium's network process, the server's WebSocket and JSON reading),
#: the server (the engine, packing), the answer's way back.
WIRE = ("page → server", "in the server", "server → page")
PARTS = ("event → handler", "handler → answer", "answer → drawn", "drawn → frame",
         "frame → painted")


def report(title: str, base: dict, drag: dict) -> None:
    print(title)
    print(f"  baseline (empty update)  {summary(base['samples'])}")
    print(f"  node drag, re-bent       {summary(drag['samples'])}")
    print(f"  of which the engine      {summary(drag['engine'])}  (baseline: "
          f"{statistics.median(base['engine']):.2f} ms)")
    print(f"  the engine's CPU time    {summary(drag['engineCpu'])}")
    b, g = np.median(base["parts"], axis=0), np.median(drag["parts"], axis=0)
    for name, x, y in zip(PARTS, b, g, strict=True):
        print(f"    {name:18s} median {y:6.1f} ms   (baseline {x:6.1f} ms)")
        if name == "handler → answer":
            wb, wg = np.median(base["wire"], axis=0), np.median(drag["wire"], axis=0)
            for part, u, v in zip(WIRE, wb, wg, strict=True):
                print(f"      {part:16s} median {v:6.2f} ms   (baseline {u:6.2f} ms)")
    mb, md = statistics.median(base["samples"]), statistics.median(drag["samples"])
    pb, pd = np.percentile(base["samples"], 95), np.percentile(drag["samples"], 95)
    print(f"  | {title.split(':')[0]} | {md:.0f} ms | {pd:.0f} ms | {mb:.0f} ms | {pb:.0f} ms "
          f"| {md / mb:.1f}× |")


def main() -> None:
    if not Path(CHROMIUM).exists():
        print("bench_editor: Debian's chromium is not installed (make system-deps)")
        return
    d, _ = path_20_beziers_10_corners()
    data = {"skeletal": 1, "canvas": {"width": 1000, "height": 400},
            "strokes": {"bands": bands_definition()},
            "items": [{"type": "application", "stroke": "bands", "path": d, "width": 24,
                       "joint": "round"}]}
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    print("Editor: drag a path node of a 3,000-vertex curved flesh along 20 Béziers + 10 "
          "corners; pointer event → picture painted in the page:")
    with tempfile.TemporaryDirectory() as folder:
        doc = Path(folder) / "bench.json"
        doc.write_text(json.dumps(data))
        os.environ.setdefault("PYTHONUNBUFFERED", "1")
        for title, args in (("60 Hz display: frames at the display's rate", []),
                            ("unthrottled frames: the work alone", UNTHROTTLED)):
            report(title, run("baseline", doc, args), run("drag", doc, args))
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")


if __name__ == "__main__":
    main()
