"""Drawing in a real browser: pen with pressure and tilt, palette, node editing,
undo/redo, selection, stroke definition, import, export — each checked in the
saved document and, against the CLI's own rendering, on the page."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString, MultiPoint

import skeletal
from skeletal.geometry.svgpath import parse_path
from skeletal.io.svg_import import parse_svg_stroke
from tests.editor.conftest import read_doc, wait_for
from tests.editor.drive import Input, item_count, page_rings, wave


@pytest.fixture(scope="module")
def doc(tmp_path_factory):
    return tmp_path_factory.mktemp("drawing") / "drawing.json"


@pytest.fixture(scope="module")
def page(browser, start_server, doc):
    server = start_server(doc)
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    pg = context.new_page()
    errors = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(server.url)
    pg.wait_for_selector("[data-testid='stroke:library:rope']")
    pg.errors = errors
    pg.server = server
    yield pg
    context.close()
    assert not errors, errors


def items(doc):
    return read_doc(doc)["items"] if Path(doc).exists() else []


def wait_items(page, doc, n):
    wait_for(lambda: len(items(doc)) == n)
    page.wait_for_function("n => document.querySelectorAll('#items [data-item]').length === n",
                           arg=n)


def wait_revision(page, doc, before):
    """Wait until the page shows a revision after ``before`` (the file is saved first)."""
    try:
        page.wait_for_function("r => Number(document.querySelector('[data-testid=canvas]')"
                               ".dataset.revision) > r", arg=before, timeout=10_000)
    except Exception:
        raise AssertionError(f"no new revision; page messages: {messages(page)}") from None
    return read_doc(doc)


def messages(page) -> list[str]:
    return page.eval_on_selector_all("#log li", "els => els.map(e => e.textContent)")


def revision(page) -> int:
    return int(page.get_attribute("[data-testid=canvas]", "data-revision") or 0)


def path_points(d: str, n=400) -> np.ndarray:
    sp = parse_path(d)[0]
    t = np.linspace(0, 1, 20)[:, None]
    pts = [sp.start[None, :]]
    p0 = sp.start
    for c1, c2, e in sp.ctrl:
        pts.append((1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t * t * c2
                   + t ** 3 * e)
        p0 = e
    return np.vstack(pts)


def test_pen_draws_with_pressure_and_tilt(page, doc):
    pen = Input(page)
    samples = wave(150, 200, 450, 60, n=70, pressure=(0.2, 1.0), tilt=(0, 40))
    pen.stroke(samples)
    wait_items(page, doc, 1)
    item = items(doc)[0]
    assert item["type"] == "application" and item["stroke"] == "library:tapered-ink"
    # the path follows the pointer within a screen pixel or two, with few cubics
    drawn = LineString([s[:2] for s in samples])
    fitted = path_points(item["path"])
    zoom = page.evaluate("window.editor.zoom")
    assert drawn.hausdorff_distance(LineString(fitted)) < 2.5 / zoom
    assert len(parse_path(item["path"])[0].kinds) <= 8
    # pressure 0.2 → 1.0 gives width factors 0.4 → 2.0 (pressure / 0.5)
    wp = np.array(item["width_profile"])
    assert wp[0, 0] == 0 and wp[-1, 0] == 1
    assert abs(np.interp(0.0, wp[:, 0], wp[:, 1]) - 0.4) < 0.06
    assert abs(np.interp(1.0, wp[:, 0], wp[:, 1]) - 2.0) < 0.06
    assert abs(np.interp(0.5, wp[:, 0], wp[:, 1]) - 1.2) < 0.15
    # tilt toward +y (the pen leans down the page): where the wave runs along x
    # the arrow is along the normal (shear 0), where it climbs it is sheared
    sp = np.array(item["shear_profile"])
    assert np.max(np.abs(sp[:, 1])) > 20
    assert abs(np.interp(0.25, sp[:, 0], sp[:, 1])) < 12
    assert page.locator('[data-testid=canvas] [data-item="0"] path').count() >= 1


def test_palette_library_stroke_with_mouse(page, doc):
    page.click("[data-testid='stroke:library:rope']")
    Input(page).stroke(wave(150, 420, 450, -40, n=40), pointer="mouse")
    wait_items(page, doc, 2)
    item = items(doc)[1]
    assert item["stroke"] == "library:rope"
    assert "width_profile" not in item and "shear_profile" not in item  # a mouse: constant


def test_page_shows_what_the_cli_renders(page, doc, tmp_path):
    out = tmp_path / "geometry.json"
    subprocess.run([sys.executable, "-m", "skeletal", "render", str(doc), "-o", str(out)],
                   check=True)
    shapes = json.loads(out.read_text())["shapes"]
    cli = [np.array(sp["points"]) for s in shapes for sp in s["subpaths"]]
    shown = [r for i in range(item_count(page)) for r in page_rings(page, i)]
    assert len(shown) == len(cli)
    for a, b in zip(shown, cli, strict=True):
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) < 0.006  # page rounds to 0.01


def _alpha(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))[..., 3].astype(float) / 255


def test_page_and_cli_pictures_match_in_resvg(page, doc, tmp_path):
    """What the page draws and what the CLI writes, both rasterised by resvg (an
    independent renderer): the same ink, pixel for pixel up to anti-aliasing."""
    import resvg_py

    shown = page.evaluate("""() => {
        const vb = document.querySelector('[data-testid=canvas]').getAttribute('viewBox');
        const [, , w, h] = vb.split(' ');
        return `<svg xmlns="http://www.w3.org/2000/svg" width="${w}" height="${h}" ` +
            `viewBox="${vb}">${document.getElementById('items').innerHTML}</svg>`;
    }""")
    out = tmp_path / "cli.svg"
    subprocess.run([sys.executable, "-m", "skeletal", "render", str(doc), "-o", str(out)],
                   check=True)
    a = _alpha(resvg_py.svg_to_bytes(svg_string=shown))
    b = _alpha(resvg_py.svg_to_bytes(svg_string=out.read_text()))
    assert a.shape == b.shape and b.sum() > 1000
    ink_a, ink_b = a > 0.5, b > 0.5
    iou = (ink_a & ink_b).sum() / (ink_a | ink_b).sum()
    assert iou > 0.99
    assert np.abs(a - b).mean() < 0.01


def test_polyline_tool(page, doc):
    page.click("[data-testid='tool:polyline']")
    inp = Input(page)
    for x, y in ((650, 100), (720, 200), (650, 300)):
        inp.click(x, y)
    inp.click(700, 400, clicks=2)
    wait_items(page, doc, 3)
    item = items(doc)[2]
    nodes = parse_path(item["path"])[0].nodes()
    assert np.allclose(nodes, [(650, 100), (720, 200), (650, 300), (700, 400)], atol=0.02)
    assert set(parse_path(item["path"])[0].kinds) == {0}


def test_node_edit_undo_redo(page, doc):
    page.click("[data-testid='tool:select']")
    inp = Input(page)
    inp.click(720, 200)  # on the polyline's stroke near its second node
    page.wait_for_selector("[data-testid='node:1']")
    before = items(doc)[2]["path"]
    rev = revision(page)
    inp.drag((720, 200), (760, 230))
    after = wait_revision(page, doc, rev)["items"][2]["path"]
    assert np.allclose(parse_path(after)[0].nodes()[1], (760, 230), atol=0.05)
    rev = revision(page)
    page.click("[data-testid=undo]")
    assert wait_revision(page, doc, rev)["items"][2]["path"] == before
    rev = revision(page)
    page.keyboard.press("Control+Shift+Z")
    assert wait_revision(page, doc, rev)["items"][2]["path"] == after
    rev = revision(page)
    page.keyboard.press("Control+z")
    assert wait_revision(page, doc, rev)["items"][2]["path"] == before
    page.click("[data-testid=redo]")
    wait_for(lambda: items(doc)[2]["path"] == after)


def _one_item_cli_rings(doc, item, tmp_path) -> list[np.ndarray]:
    """The CLI's rendering (geometry JSON) of a copy of ``doc`` holding only ``item``."""
    data = {**read_doc(doc), "items": [item]}
    one, out = tmp_path / "one.json", tmp_path / "one-geometry.json"
    one.write_text(json.dumps(data))
    subprocess.run([sys.executable, "-m", "skeletal", "render", str(one), "-o", str(out)],
                   check=True)
    return [np.array(sp["points"]) for s in json.loads(out.read_text())["shapes"]
            for sp in s["subpaths"]]


def test_handle_drag_rebends_live(page, doc, tmp_path):
    """Dragging a Bézier handle of the pen stroke: the stroke is re-bent while the
    pointer moves (a preview replaces the item), the saved path has exactly that
    control point moved, and the page then shows what the CLI renders."""
    page.click("[data-testid='tool:select']")
    inp = Input(page)
    inp.click(150, 200)  # on the pen stroke's start
    handle = page.locator("[data-testid^='handle:']").first
    handle.wait_for()
    before_item = items(doc)[0]
    before = page_rings(page, 0)
    x, y = float(handle.get_attribute("cx")), float(handle.get_attribute("cy"))
    rev = revision(page)
    inp.press(x, y)
    for k in range(1, 7):
        inp.move(x + 25 * k / 6, y - 30 * k / 6)
    # the answer to the last move (latest wins: earlier ones may have been dropped)
    page.wait_for_function("() => { const p = window.editor.lastPreview;"
                           " return p && p.index === 0 && p.seq === window.editor.socket.seq; }")
    assert page.evaluate("() => window.editor.items.group(0).style.display") == "none"
    live = [np.array(v).reshape(-1, 2) for v in page.eval_on_selector_all(
        "[data-testid=preview] path", "els => els.map(e => e.getAttribute('d')"
        ".split(/[MLZ ]+/).filter(Boolean).map(Number))")]
    assert sum(len(r) for r in live) > 0
    assert not all(a.shape == b.shape and np.allclose(a, b, atol=0.5)
                   for a, b in zip(live, before, strict=False))
    inp.release(x + 25, y - 30)
    after_item = wait_revision(page, doc, rev)["items"][0]
    assert {k: v for k, v in after_item.items() if k != "path"} == \
        {k: v for k, v in before_item.items() if k != "path"}
    old, new = parse_path(before_item["path"])[0], parse_path(after_item["path"])[0]
    assert np.array_equal(old.kinds, new.kinds)
    moved = np.argwhere(np.abs(new.ctrl - old.ctrl).max(axis=2) > 1e-3)
    assert len(moved) == 1 and moved[0][1] in (0, 1)  # one handle, no node
    seg, which = moved[0]
    assert np.allclose(new.ctrl[seg, which] - old.ctrl[seg, which], (25, -30), atol=2e-3)
    assert np.allclose(new.start, old.start)
    shown, cli = page_rings(page, 0), _one_item_cli_rings(doc, after_item, tmp_path)
    assert len(shown) == len(cli)
    for a, b in zip(shown, cli, strict=True):
        assert a.shape == b.shape and np.max(np.abs(a - b)) < 0.006
    assert not all(a.shape == b.shape and np.allclose(a, b, atol=0.5)
                   for a, b in zip(shown, before, strict=False))
    rev = revision(page)
    page.click("[data-testid=undo]")
    assert wait_revision(page, doc, rev)["items"][0] == before_item


def test_width_arrow(page, doc):
    inp = Input(page)
    page.click("[data-testid='tool:select']")
    inp.click(705, 165)
    tip = page.locator("[data-testid=width-arrow]")
    tip.wait_for()
    cx, cy = (float(tip.get_attribute(k)) for k in ("cx", "cy"))
    rev = revision(page)
    inp.drag((cx, cy), (650 + 2 * (cx - 650), 100 + 2 * (cy - 100)))
    item = wait_revision(page, doc, rev)["items"][2]
    assert item["width"] == pytest.approx(48, abs=0.5)
    assert abs(item["shear"]) < 1
    # along the path's direction by as much as across it: sheared by 45°
    cx, cy = (float(tip.get_attribute(k)) for k in ("cx", "cy"))
    nodes = parse_path(item["path"])[0].nodes()
    t = (nodes[1] - nodes[0]) / np.linalg.norm(nodes[1] - nodes[0])
    rev = revision(page)
    inp.drag((cx, cy), (cx + 24 * t[0], cy + 24 * t[1]))
    item = wait_revision(page, doc, rev)["items"][2]
    assert abs(item["shear"]) == pytest.approx(45, abs=1.5)
    assert item["width"] == pytest.approx(48 * np.sqrt(2), abs=1)


def test_palette_gives_the_selection_its_stroke(page, doc):
    page.click("[data-testid='tool:select']")
    page.evaluate("() => window.editor.select([0, 1])")
    before = items(doc)
    rev = revision(page)
    page.click("[data-testid='stroke:library:chain']")
    after = wait_revision(page, doc, rev)["items"]
    assert [it["stroke"] for it in after[:2]] == ["library:chain"] * 2
    assert [{**it, "stroke": None} for it in after] == [{**it, "stroke": None} for it in before]
    rev = revision(page)
    page.click("[data-testid=undo]")
    assert wait_revision(page, doc, rev)["items"] == before
    page.evaluate("() => window.editor.select([])")
    page.click("[data-testid='stroke:library:tapered-ink']")  # back to drawing's default


def test_move_order_delete(page, doc):
    inp = Input(page)
    first = items(doc)
    inp.click(705, 165)  # on the polyline's first leg, away from its nodes
    rev = revision(page)
    inp.drag((705, 165), (685, 175))
    moved = wait_revision(page, doc, rev)["items"]
    n0, n1 = (parse_path(it["path"])[0].nodes() for it in (first[2], moved[2]))
    assert np.allclose(n1 - n0, [-20, 10], atol=0.02)
    rev = revision(page)
    page.keyboard.press("Shift+BracketLeft")  # to the back
    assert wait_revision(page, doc, rev)["items"][0] == moved[2]
    rev = revision(page)
    page.click("[data-testid='order:front']")
    assert wait_revision(page, doc, rev)["items"][2] == moved[2]
    rev = revision(page)
    page.keyboard.press("Delete")
    assert wait_revision(page, doc, rev)["items"] == moved[:2]
    page.click("[data-testid=undo]")
    wait_items(page, doc, 3)


def test_snap_to_path_end(page, doc):
    page.click("[data-testid='tool:pen']")
    end = parse_path(items(doc)[0]["path"])[0].nodes()[-1]
    samples = [(end[0] + 3 + 4 * k, end[1] + 2 + 6 * k) for k in range(20)]
    Input(page).stroke(samples, pointer="mouse")
    wait_items(page, doc, 4)
    start = parse_path(items(doc)[3]["path"])[0].start
    assert np.allclose(start, end, atol=0.01)


def test_define_stroke_and_apply_it(page, doc):
    before = items(doc)
    page.click("[data-testid='tool:select']")
    inp = Input(page)
    shown_before = [r for i in (0, 1) for r in page_rings(page, i)]
    inp.click(150, 200)
    inp.click(150 + 450 * 0.75, 420 + 40, modifiers=8)  # shift-click the rope
    page.wait_for_function("() => window.editor.selection.size === 2")
    page.click("[data-testid=make-stroke]")
    page.fill("[data-testid='define:name']", "wavy pair")
    assert page.is_disabled("[data-testid='define:anchor:0']")  # applications: no anchors
    page.click("[data-testid='define:create']")
    wait_for(lambda: "wavy pair" in read_doc(doc).get("strokes", {}))
    data = read_doc(doc)
    definition = data["strokes"]["wavy pair"]
    assert definition["flesh"] == before[:2]
    assert [it for it in data["items"] if it.get("stroke") == "wavy pair"]
    wait_items(page, doc, 3)
    # applied along its own backbone, the stroke draws its flesh as before
    index = next(i for i, it in enumerate(data["items"]) if it.get("stroke") == "wavy pair")
    shown = np.vstack(page_rings(page, index))
    ref = np.vstack(shown_before)
    assert MultiPoint(shown).convex_hull.symmetric_difference(
        MultiPoint(ref).convex_hull).area < 0.01 * MultiPoint(ref).convex_hull.area
    # it joins the palette; drawing with it applies it
    page.click("[data-testid='stroke:wavy pair']")
    page.click("[data-testid='tool:pen']")
    Input(page).stroke(wave(100, 520, 500, 30, n=40), pointer="mouse")
    wait_items(page, doc, 4)
    assert items(doc)[3]["stroke"] == "wavy pair"
    skeletal.load(doc)  # the saved document is valid for the CLI


def test_editing_a_definition_changes_every_application(page, doc):
    data = read_doc(doc)
    uses = [i for i, it in enumerate(data["items"]) if it.get("stroke") == "wavy pair"]
    assert len(uses) >= 2
    before = [np.vstack(page_rings(page, i)) for i in uses]
    page.click("[data-testid='tool:select']")
    page.evaluate("i => window.editor.select([i])", uses[1])
    field = page.locator("[data-testid='definition:thickness']")
    field.fill("400")
    rev = revision(page)
    field.press("Enter")
    data = wait_revision(page, doc, rev)
    assert data["strokes"]["wavy pair"]["thickness"] == 400
    for i, old in zip(uses, before, strict=True):
        new = np.vstack(page_rings(page, i))
        if "width" in data["items"][i]:  # a thicker definition draws thinner at a fixed width
            assert new.shape != old.shape or not np.allclose(new, old, atol=0.5)
        else:  # along its own backbone at width = thickness: the flesh itself, still
            assert new.shape == old.shape and np.allclose(new, old, atol=0.02)
    rev = revision(page)
    page.click("[data-testid=undo]")
    assert "thickness" not in wait_revision(page, doc, rev)["strokes"]["wavy pair"]


def test_import_svg_by_picker_and_drop(page, doc):
    svg = (Path(__file__).parent.parent / "data" / "inkscape-arrow.svg").read_bytes()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parse_svg_stroke(svg, "x.svg", name="x")
    page.set_input_files("[data-testid=import-file]", str(Path(__file__).parent.parent / "data"
                                                          / "inkscape-arrow.svg"))
    wait_for(lambda: "inkscape-arrow" in read_doc(doc).get("strokes", {}))
    assert read_doc(doc)["strokes"]["inkscape-arrow"] == {"svg": "inkscape-arrow.svg"}
    assert (doc.parent / "inkscape-arrow.svg").read_bytes() == svg
    page.wait_for_selector("[data-testid='stroke:inkscape-arrow']")
    shown = page.locator("#log li.warning").count()
    assert shown == len(caught)
    # drag and drop: a file dropped on the stage
    marked = svg.replace(b"<svg", b"<svg data-copy='1'", 1).decode()
    page.evaluate("""text => {
        const dt = new DataTransfer();
        dt.items.add(new File([text], 'dropped arrow.svg', {type: 'image/svg+xml'}));
        document.getElementById('stage').dispatchEvent(new DragEvent('drop', {dataTransfer: dt,
            bubbles: true, cancelable: true}));
    }""", marked)
    wait_for(lambda: "dropped arrow" in read_doc(doc).get("strokes", {}))
    assert (doc.parent / "dropped-arrow.svg").read_text() == marked
    skeletal.load(doc)


def test_export_uses_the_cli_writers(page, doc, tmp_path):
    if not items(doc):  # on its own: draw something to export (the document is created)
        Input(page).stroke(wave(150, 200, 450, 60, n=30))
        wait_items(page, doc, 1)
    for fmt in ("svg", "png", "pdf"):
        response = page.request.get(f"{page.server.origin}/export?format={fmt}")
        assert response.ok
        out = tmp_path / f"cli.{fmt}"
        subprocess.run([sys.executable, "-m", "skeletal", "render", str(doc), "-o", str(out)],
                       check=True)
        if fmt == "pdf":  # PDFs carry a creation date
            assert response.body()[:5] == b"%PDF-" and abs(len(response.body())
                                                          - out.stat().st_size) < 200
        else:
            assert response.body() == out.read_bytes()
