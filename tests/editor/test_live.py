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

from skeletal.geometry.svgpath import parse_path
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
def served(start_server, tmp_path_factory):
    doc = tmp_path_factory.mktemp("live") / "live.json"
    doc.write_text(json.dumps({"skeletal": 1, "canvas": {"width": 700, "height": 400},
                               "strokes": {"bands": bands()},
                               "items": [{"type": "application", "stroke": "bands",
                                          "path": PATH, "width": 30}]}))
    return start_server(doc), doc


def open_page(browser, served, script=None):
    server, doc = served
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    if script:
        context.add_init_script(script)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda e: page.errors.append(str(e)))
    page.goto(server.url)
    page.wait_for_function("() => document.querySelectorAll('#items path').length >= 2")
    page.doc = doc
    return context, page


@pytest.fixture(scope="module")
def live(browser, served):
    context, page = open_page(browser, served)
    yield page
    context.close()
    assert not page.errors, page.errors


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
      const { num } = await import('/static/pathdata.js');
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


def test_path_data_bytes_as_the_string_writer_gives_them(live):
    """The page's byte writer of path data gives exactly the concatenated ring strings
    (ringData, num), for rings of random, huge, non-finite and signed-zero values."""
    bad = live.evaluate("""async () => {
      const { ringData, ringsData } = await import('/static/pathdata.js');
      const special = [0, -0, 0.004, -0.004, 0.005, -0.005, 9.995, 99.995, 21474836.47,
                       21474836.48, -21474836.48, 1e15, -1e15, 1e20, -3.4e38, NaN,
                       Infinity, -Infinity];
      let seed = 7;
      const random = () => (seed = (seed * 48271) % 2147483647) / 2147483647;
      const failures = [];
      for (let trial = 0; trial < 40; trial++) {
        const n = 1 + Math.floor(random() * 400);
        const coords = new Float32Array(2 * n);
        for (let i = 0; i < 2 * n; i++) {
          coords[i] = random() < 0.05 ? special[Math.floor(random() * special.length)]
            : (random() - 0.5) * 10 ** Math.floor(random() * 9);
        }
        // rings of random lengths (some empty), open or closed, from a random base
        const base = Math.floor(random() * 3), rings = [];
        for (let first = 0; first < n - base;) {
          const count = Math.min(n - base - first, Math.floor(random() * 50));
          rings.push([first, count, random() < 0.5]);
          first += count || 1;
        }
        const want = rings.map(([f, c, z]) => ringData(coords, base + f, c, z)).join("");
        const got = ringsData(coords, base, rings);
        if (got !== want) failures.push([trial, got.slice(0, 80), want.slice(0, 80)]);
      }
      return failures;
    }""")
    assert bad == []


def test_pen_samples_raw_input_once(live):
    """A pen stroke takes each sample once, from raw input, with its pressure, and asks
    for its live preview there."""
    page = live
    page.click("[data-testid='tool:pen']")
    page.evaluate("""() => {
      const ed = window.editor;
      window.inked = []; window.inkOrigins = [];
      const send = ed.socket.send.bind(ed.socket);
      ed.socket.send = (m) => { if (m.op === 'ink' && m.commit) window.inked.push(m); send(m); };
      const request = ed.socket.request.bind(ed.socket);
      ed.socket.request = (channel, m) => {
        if (channel === 'ink') window.inkOrigins.push(window.event ? window.event.type : null);
        request(channel, m);
      };
    }""")
    samples = [(100 + 20 * k, 330 + 15 * math.sin(k / 2), 0.2 + 0.04 * k) for k in range(20)]
    Input(page).stroke(samples)
    page.wait_for_function("() => window.inked.length === 1")
    sent = page.evaluate("() => window.inked[0].samples")
    origins = page.evaluate("() => window.inkOrigins")
    assert origins and set(origins) == {"pointerrawupdate"}
    assert len(sent) == len(samples)
    zoom = page.evaluate("window.editor.zoom")
    assert np.allclose(np.array(sent)[:, :2], np.array(samples)[:, :2], atol=1 / zoom)
    assert np.allclose(np.array(sent)[1:, 2], np.array(samples)[1:, 2], atol=0.01)


def test_node_drag_without_raw_input(browser, served, tmp_path):
    """In a browser without pointerrawupdate the page asks on pointermove, and the
    drag ends with the same saved path and picture."""
    context, page = open_page(browser, served,
                              "delete window.onpointerrawupdate;")
    try:
        assert not page.evaluate("() => window.editor.tools.rawInput")
        page.click("[data-testid='tool:select']")
        page.evaluate("() => window.editor.select([0])")
        page.evaluate(SPY)
        node = page.locator("#overlay rect[data-role=point]").nth(1)
        box = [float(node.get_attribute(a)) for a in ("x", "y", "width", "height")]
        x, y = box[0] + box[2] / 2, box[1] + box[3] / 2
        inp = Input(page)
        inp.press(x, y)
        for k in range(1, 5):
            inp.move(x - 6 * k, y + 5 * k)
        page.wait_for_function("() => { const p = window.editor.lastPreview;"
                               " return p && p.seq === window.editor.socket.seq; }")
        assert set(page.evaluate("() => window.origins")) == {"pointermove"}
        rev = int(page.get_attribute("[data-testid=canvas]", "data-revision") or 0)
        inp.release(x - 24, y + 20)
        page.wait_for_function("r => Number(document.querySelector('[data-testid=canvas]')"
                               ".dataset.revision) > r", arg=rev)
        item = read_doc(page.doc)["items"][0]
        assert item["path"] == page.evaluate("() => window.sent[window.sent.length - 1]"
                                             ".item.path")
        assert np.allclose(parse_path(item["path"])[0].nodes()[1], (x - 24, y + 20),
                           atol=2e-3)
        assert same_rings(page_rings(page, 0), cli_rings(page.doc, item, tmp_path))
        assert not page.errors, page.errors
    finally:
        context.close()


OVERLAY_SPY = """() => {
  const tools = window.editor.tools;
  window.overlaid = [];
  const draw = tools.drawOverlay.bind(tools);
  tools.drawOverlay = (...args) => {
    const drag = tools.drag, origin = window.event ? window.event.type : null;
    if (drag && drag.kind === 'point') window.overlaid.push(origin);
    draw(...args);
  };
}"""


def test_node_drag_overlay_goes_with_its_preview(live):
    """On raw input the nodes are moved when the preview they belong to is drawn (one
    frame shows both); when answers come later than a frame, the overlay follows the
    pointer's frame-aligned events by itself."""
    page = live
    page.click("[data-testid='tool:select']")
    page.evaluate("() => window.editor.select([0])")
    page.evaluate(SPY)
    page.evaluate(OVERLAY_SPY)
    node = page.locator("#overlay rect[data-role=point]").nth(2)
    box = [float(node.get_attribute(a)) for a in ("x", "y", "width", "height")]
    x, y = box[0] + box[2] / 2, box[1] + box[3] / 2
    inp = Input(page)
    inp.press(x, y)
    for k in range(1, 5):
        inp.move(x + 3 * k, y - 4 * k)
        page.wait_for_function("() => { const p = window.editor.lastPreview;"
                               " return p && p.seq === window.editor.socket.seq; }")
    overlaid = page.evaluate("() => window.overlaid")
    assert overlaid.count("message") >= 4
    # by itself (on a pointer event) only where its preview was later than a frame, which
    # a loaded machine may cause
    late = page.evaluate("() => window.editor.tools.lateOverlays")
    assert set(overlaid) <= {"message", "pointermove"}
    assert overlaid.count("pointermove") <= late
    # answers held back for 150 ms: the nodes do not wait for them
    page.evaluate("""() => {
      window.overlaid = [];
      const ws = window.editor.socket.ws, send = ws.send.bind(ws);
      window.restoreSend = () => { ws.send = send; };
      ws.send = (m) => setTimeout(() => send(m), 150);
    }""")
    for k in range(5, 9):
        inp.move(x + 3 * k, y - 4 * k)
        page.wait_for_timeout(40)
    page.wait_for_function("() => window.overlaid.includes('pointermove')")
    moved = [float(node.get_attribute(a)) for a in ("x", "y", "width", "height")]
    page.wait_for_function("() => { const p = window.editor.lastPreview;"
                           " return p && p.seq === window.editor.socket.seq; }")
    rev = int(page.get_attribute("[data-testid=canvas]", "data-revision") or 0)
    inp.release(x + 24, y - 32)
    page.wait_for_function("r => Number(document.querySelector('[data-testid=canvas]')"
                           ".dataset.revision) > r", arg=rev)
    page.evaluate("() => window.restoreSend()")
    assert moved[0] + moved[2] / 2 > x + 12


STATUS_SPY = """() => {
  const ed = window.editor, status = ed.pointerStatus;
  window.statusWrites = [];
  new MutationObserver((records) => { window.statusWrites.push(records.length); })
    .observe(document.getElementById('status-pointer'),
             {characterData: true, childList: true, subtree: true});
  window.statusShown = [];
  const show = status.show.bind(status);
  status.show = () => {
    const before = status.text.data;
    show();
    if (status.text.data !== before) window.statusShown.push(window.event?.type ?? null);
  };
}"""


def test_node_drag_selection_box_and_status_follow_the_preview(live):
    """During a node drag the selection box is the box of the picture shown (the
    preview's, not the item's before the drag), and the pointer's position in the
    status bar is written with the preview it belongs to, and only when it changes."""
    page = live
    page.click("[data-testid='tool:select']")
    page.evaluate("() => window.editor.select([0])")
    page.evaluate(SPY)
    page.evaluate(STATUS_SPY)
    before = page.evaluate("() => window.editor.items.bbox(0)")
    node = page.locator("#overlay rect[data-role=point]").nth(1)
    box = [float(node.get_attribute(a)) for a in ("x", "y", "width", "height")]
    x, y = box[0] + box[2] / 2, box[1] + box[3] / 2
    inp = Input(page)
    inp.press(x, y)
    px = page.evaluate("() => window.editor.pixel")
    for k in range(1, 5):
        inp.move(x + 5 * k, y + 40 * k)  # down, well past the item's old box
        page.wait_for_function("() => { const p = window.editor.lastPreview;"
                               " return p && p.seq === window.editor.socket.seq; }")
        shown = page.evaluate("() => window.editor.lastPreview.items[0].bbox")
        sel = page.locator("#overlay rect.sel-box")
        assert sel.count() == 1
        got = [float(sel.get_attribute(a)) for a in ("x", "y", "width", "height")]
        want = [shown[0] - 3 * px, shown[1] - 3 * px, shown[2] - shown[0] + 6 * px,
                shown[3] - shown[1] + 6 * px]
        assert np.allclose(got, want, atol=1e-6)
        # the pointer's position, as shown with this preview
        text = page.text_content("#status-pointer")
        p = page.evaluate("() => window.editor.tools.drag.last")
        assert text == f"{p[0]:.1f}, {p[1]:.1f}"
    assert shown[3] > before[3] + 60  # the box grew with the picture
    # on raw input the status is written with the previews, on its own frame only where
    # a preview was later than a frame (a loaded machine)
    shown_on = page.evaluate("() => window.statusShown")
    late = page.evaluate("() => window.editor.tools.lateOverlays")
    assert shown_on.count("pointermove") <= late
    assert "message" in shown_on
    # writing the same position again changes nothing on the page
    writes = page.evaluate("() => window.statusWrites.length")
    page.evaluate("() => { const s = window.editor.pointerStatus; s.at([1, 2]); s.at([1, 2]); }")
    page.wait_for_function("n => window.statusWrites.length > n", arg=writes)
    page.wait_for_timeout(50)
    assert page.evaluate("() => window.statusWrites.length") == writes + 1
    rev = int(page.get_attribute("[data-testid=canvas]", "data-revision") or 0)
    inp.release(x + 20, y + 160)
    page.wait_for_function("r => Number(document.querySelector('[data-testid=canvas]')"
                           ".dataset.revision) > r", arg=rev)
    # after the drag the box is the saved item's
    after = page.evaluate("() => window.editor.items.bbox(0)")
    sel = page.locator("#overlay rect.sel-box")
    got = [float(sel.get_attribute(a)) for a in ("x", "y")]
    assert np.allclose(got, [after[0] - 3 * px, after[1] - 3 * px], atol=1e-6)
