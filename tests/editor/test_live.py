"""Live re-bending while a node is dragged, in a real browser: requests go out on
raw pointer input, each preview shown is the CLI's picture of the item sent (at
the preview's tolerance), the picture after pointerup is the CLI's at the
document's tolerance, and the overlay's elements are kept and moved in place."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from tests.editor.conftest import read_doc
from tests.editor.drive import Input, page_rings

#: A node in the middle of a curved path (page units), and the page's canvas.
PATH = "M 60 200 C 120 120 200 120 260 200 C 320 280 400 280 460 200 C 520 120 600 140 640 200"
NODE = (260.0, 200.0)

SPY = """() => {
  const ed = window.editor;
  window.sent = [];
  const send = ed.socket.send.bind(ed.socket);
  ed.socket.send = (m) => { if (m.op === 'preview') window.sent.push(m); send(m); };
  window.origins = [];
  const request = ed.socket.request.bind(ed.socket);
  ed.socket.request = (channel, m) => {
    if (channel === 'preview') window.origins.push(window.event ? window.event.type : null);
    request(channel, m);
  };
}"""


def bands(n=150) -> dict:
    """Two closed wavy bands of ``2n`` vertices each (definition 0..100 × -10..10)."""
    x = np.linspace(0, 100, n)
    flesh = []
    for k, y0 in enumerate((-4.0, 4.0)):
        top = np.column_stack([x, y0 - 2 + 1.5 * np.sin(x / 4 + k)])
        bot = np.column_stack([x[::-1], y0 + 2 + 1.5 * np.sin(x[::-1] / 5 + k)])
        flesh.append({"type": "polygon", "points": np.round(np.vstack([top, bot]), 4).tolist(),
                      "fill": ["#c33", "#36c"][k]})
    return {"backbone": [[0, 0], [100, 0]], "thickness": 20, "flesh": flesh}


@pytest.fixture(scope="module")
def live(browser, start_server, tmp_path_factory):
    doc = tmp_path_factory.mktemp("live") / "live.json"
    doc.write_text(json.dumps({"skeletal": 1, "canvas": {"width": 700, "height": 400},
                               "strokes": {"bands": bands()},
                               "items": [{"type": "application", "stroke": "bands",
                                          "path": PATH, "width": 30}]}))
    server = start_server(doc)
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server.url)
    page.wait_for_function("() => document.querySelectorAll('#items path').length >= 2")
    page.doc = doc
    yield page
    context.close()
    assert not errors, errors


def cli_rings(doc, item, folder, tolerance=None) -> list[np.ndarray]:
    """The CLI's picture (geometry JSON) of the document with ``item`` as its only item."""
    one, out = folder / "one.json", folder / "one-geometry.json"
    one.write_text(json.dumps({**read_doc(doc), "items": [item]}))
    args = [sys.executable, "-m", "skeletal", "render", str(one), "-o", str(out)]
    if tolerance is not None:
        args += ["--tolerance", repr(tolerance)]
    subprocess.run(args, check=True)
    return [np.array(sp["points"]) for s in json.loads(out.read_text())["shapes"]
            for sp in s["subpaths"]]


def preview_rings(page) -> list[np.ndarray]:
    ds = page.eval_on_selector_all("[data-testid=preview] path",
                                   "els => els.map(e => e.getAttribute('d'))")
    return [np.array([float(v) for v in part.replace("L", " ").replace("Z", " ").split()])
            .reshape(-1, 2) for d in ds for part in d.split("M")[1:]]


def same_rings(a: list[np.ndarray], b: list[np.ndarray], atol=0.006) -> bool:
    """Equal rings to the page's two decimals (and float32)."""
    return len(a) == len(b) and all(x.shape == y.shape and np.max(np.abs(x - y)) < atol
                                    for x, y in zip(a, b, strict=True))


def test_node_drag_previews_are_the_engines_pictures(live, tmp_path):
    page = live
    assert page.evaluate("() => window.editor.tools.rawInput")  # chromium has pointerrawupdate
    page.click("[data-testid='tool:select']")
    page.evaluate("() => window.editor.select([0])")
    page.evaluate(SPY)
    node = page.locator("#overlay rect[data-role=point]").nth(1)
    element = node.element_handle()
    inp = Input(page)
    x, y = NODE
    inp.press(x, y)
    shown = []
    for k in range(1, 6):
        x, y = NODE[0] + 8 * k, NODE[1] + 25 * math.sin(k)
        inp.move(x, y)
        page.wait_for_function("() => { const p = window.editor.lastPreview;"
                               " return p && p.seq === window.editor.socket.seq; }")
        seq = page.evaluate("() => window.editor.lastPreview.seq")
        message = page.evaluate("s => window.sent.find(m => m.seq === s)", seq)
        shown.append((message, preview_rings(page)))
        # the node under the pointer is the same element, moved (the overlay is updated
        # in place during the drag)
        assert element.evaluate("e => e.isConnected")
        box = [float(element.get_attribute(a)) for a in ("x", "y", "width", "height")]
        assert np.allclose([box[0] + box[2] / 2, box[1] + box[3] / 2], (x, y), atol=1e-6)
    # every request during the drag was made on raw input, before the frame's pointermove
    origins = page.evaluate("() => window.origins")
    assert origins and set(origins) == {"pointerrawupdate"}
    # each preview is what the CLI draws of the item sent, at the preview's tolerance
    for message, rings in shown[::2]:
        tolerance = max(message["render_tolerance"], 0.05)
        assert same_rings(rings, cli_rings(page.doc, message["item"], tmp_path, tolerance))
    assert not same_rings(shown[0][1], shown[-1][1])
    # (the tolerance matters: the document's gives another picture)
    assert not same_rings(shown[-1][1], cli_rings(page.doc, shown[-1][0]["item"], tmp_path))
    rev = int(page.get_attribute("[data-testid=canvas]", "data-revision") or 0)
    inp.release(x, y)
    page.wait_for_function("r => Number(document.querySelector('[data-testid=canvas]')"
                           ".dataset.revision) > r", arg=rev)
    # after pointerup: the saved item is the last one previewed, drawn at the
    # document's tolerance exactly as the CLI renders it
    item = read_doc(page.doc)["items"][0]
    assert item == shown[-1][0]["item"]
    assert page.locator("[data-testid=preview] path").count() == 0
    assert same_rings(page_rings(page, 0), cli_rings(page.doc, item, tmp_path))


def test_ring_numbers_as_javascript_prints_them(live):
    """The page's fast number printing gives String(Math.round(v * 100) / 100) exactly."""
    bad = live.evaluate("""async () => {
      const { num } = await import('/static/view.js');
      const values = [0, -0, 0.004, -0.004, 0.005, -0.005, 0.015, 1.005, -1.005, 0.1, 0.5,
                      -0.5, 9.99, 10, 99.995, 123456.785, -98765.4321, 1e-9, 2.675, 1e15, -1e15];
      let seed = 1;
      for (let i = 0; i < 20000; i++) {
        seed = (seed * 48271) % 2147483647;
        const u = seed / 2147483647;
        values.push((u - 0.5) * 10 ** (i % 9), Math.fround((u - 0.3) * 2000));
      }
      return values.filter(v => num(v) !== String(Math.round(v * 100) / 100))
        .map(v => [v, num(v), String(Math.round(v * 100) / 100)]);
    }""")
    assert bad == []
