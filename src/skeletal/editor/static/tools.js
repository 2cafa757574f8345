// The tools: pen (drag to draw), polyline (click points), select (move, marquee,
// nodes, handles, width arrow), and the keyboard shortcuts.

import { el, syncChildren } from "./view.js";
import { clonePaths, distanceToPath, editPoints, movedItem, pathData, pathEnds } from "./geometry.js";

const SNAP_PX = 10;
// how long a node drag's overlay waits for the preview it belongs to (a 60 Hz frame)
const OVERLAY_WAIT_MS = 17;
const DEFAULT_STROKE = "library:tapered-ink";

function typing(target) {
  return target && (target.tagName === "INPUT" || target.tagName === "TEXTAREA" || target.tagName === "SELECT");
}

export class Tools {
  constructor(editor) {
    this.editor = editor;
    this.tool = "pen";
    this.drag = null;
    this.polyline = null;
    this.lateOverlays = 0;  // overlays drawn by themselves because their preview was late
    const svg = editor.svg;
    svg.addEventListener("pointerdown", (e) => this.down(e));
    svg.addEventListener("pointermove", (e) => this.move(e));
    // Pointer input as soon as it reaches the page, not held for the next frame as
    // pointermove is: a re-bend is asked for at once (secure contexts only).
    this.rawInput = "onpointerrawupdate" in window;
    if (this.rawInput) svg.addEventListener("pointerrawupdate", (e) => this.rawMove(e));
    svg.addEventListener("pointerup", (e) => this.up(e));
    svg.addEventListener("pointercancel", () => this.cancel());
    svg.addEventListener("dblclick", (e) => { if (this.tool === "polyline") { e.preventDefault(); this.finishPolyline(); } });
    for (const b of document.querySelectorAll("[data-tool]")) b.onclick = () => this.use(b.dataset.tool);
    window.addEventListener("keydown", (e) => this.key(e));
    this.use("pen");
  }

  use(tool) {
    this.cancel();
    this.tool = tool;
    for (const b of document.querySelectorAll("[data-tool]")) b.classList.toggle("active", b.dataset.tool === tool);
    this.editor.svg.setAttribute("class", tool);
    this.drawOverlay();
  }

  get state() { return this.editor.state; }

  strokeName() {
    return this.editor.stroke || DEFAULT_STROKE;
  }

  width() {
    const w = parseFloat(document.getElementById("pen-width").value);
    return Number.isFinite(w) && w > 0 ? w : 24;
  }

  // -- snapping ---------------------------------------------------------------
  snap(p) {
    if (!document.getElementById("snap").checked || !this.state) return null;
    let best = null, bestD = SNAP_PX * this.editor.pixel;
    this.state.items.forEach((item, i) => {
      if (item.type !== "application") return;
      const ends = pathEnds(item, this.state.paths[i]);
      if (!ends) return;
      for (const q of [ends.start, ends.end]) {
        const d = Math.hypot(q[0] - p[0], q[1] - p[1]);
        if (d < bestD) { best = q; bestD = d; }
      }
    });
    return best ? [best[0], best[1]] : null;
  }

  // -- pointer ----------------------------------------------------------------
  down(e) {
    if (e.button !== 0 || !this.state) return;
    this.editor.holdTransform(true);
    const p = this.editor.toPage(e);
    const guide = e.target.dataset?.guide;
    if (guide && this.editor.define.active) {  // a handle of the stroke being defined
      this.editor.svg.setPointerCapture(e.pointerId);
      this.drag = { kind: "guide", guide };
      return;
    }
    if (this.tool === "pen") {
      if (this.state.readonly) return;
      this.editor.svg.setPointerCapture(e.pointerId);
      const start = this.snap(p);
      this.drag = { kind: "pen", pen: e.pointerType === "pen", samples: [], snapped: !!start };
      this.sample(e, start);
    } else if (this.tool === "polyline") {
      if (this.state.readonly) return;
      const q = (!this.polyline && this.snap(p)) || p;
      const line = this.polyline;
      if (!line) this.polyline = { points: [q], at: e.timeStamp };
      else {
        // the second press of a double click adds no point
        const last = line.points[line.points.length - 1];
        const repeat = Math.hypot(q[0] - last[0], q[1] - last[1]) < 4 * this.editor.pixel && e.timeStamp - line.at < 500;
        if (!repeat) line.points.push(q);
        line.at = e.timeStamp;
      }
      this.previewPolyline(p);
    } else {
      this.downSelect(e, p);
    }
  }

  sample(e, at = null) {
    const p = at || this.editor.toPage(e);
    const pressure = e.pointerType === "pen" ? e.pressure : 0.5;
    this.drag.samples.push([p[0], p[1], pressure, e.tiltX || 0, e.tiltY || 0]);
  }

  move(e) {
    const p = this.editor.toPage(e);
    const drag = this.drag;
    // during a node drag on raw input the position is shown with the drag's overlay
    this.editor.pointerStatus.at(p, !!drag && drag.raw && (drag.kind === "point" || drag.kind === "width"));
    if (this.tool === "polyline" && this.polyline) { this.previewPolyline(p); return; }
    if (!drag) return;
    if (drag.kind === "guide") { this.editor.define.moveGuide(drag.guide, p); return; }
    if (drag.kind === "pen") {
      if (!drag.raw) this.inkSamples(e);
      this.drawTrail();
      return;
    }
    this.moveSelect(e, p);
  }

  // Pen strokes and node, handle or width drags follow raw input: the samples or
  // geometry and the request for the picture at once, the trail or overlay at the
  // next pointermove (once a frame).
  rawMove(e) {
    const drag = this.drag;
    if (!drag || !(e.buttons & 1)) return;
    if (drag.kind === "pen") {
      drag.raw = true;
      this.inkSamples(e);
    } else if (drag.kind === "point" || drag.kind === "width") {
      drag.raw = true;
      const p = this.editor.toPage(e);
      this.editor.pointerStatus.at(p, true);  // shown with the preview asked for here
      this.editSelect(drag, p);
    }
  }

  // The pen's samples of event e (all of them where the browser coalesced several),
  // and the live preview of the stroke so far asked for.
  inkSamples(e) {
    const events = e.getCoalescedEvents ? e.getCoalescedEvents() : [e];
    for (const ev of events.length ? events : [e]) this.sample(ev);
    if (this.drag.samples.length >= 2) this.editor.socket.request("ink", this.inkMessage(false));
  }

  up(e) {
    this.editor.holdTransform(false);
    const drag = this.drag;
    if (!drag) return;
    if (drag.kind === "guide") { this.drag = null; return; }
    if (drag.kind === "pen") {
      // the release reports no pressure: keep the last sample's pressure and tilt
      const p = this.editor.toPage(e), last = drag.samples[drag.samples.length - 1];
      if (Math.hypot(p[0] - last[0], p[1] - last[1]) > 1e-6) drag.samples.push([p[0], p[1], ...last.slice(2)]);
      const end = this.snap(drag.samples[drag.samples.length - 1]);
      if (end) drag.samples[drag.samples.length - 1] = [end[0], end[1], ...drag.samples[drag.samples.length - 1].slice(2)];
      const message = this.inkMessage(true);
      this.drag = null;
      this.editor.clearPreview();
      this.editor.overlay.replaceChildren();
      const length = drag.samples.reduce((s, q, i, a) => i ? s + Math.hypot(q[0] - a[i - 1][0], q[1] - a[i - 1][1]) : 0, 0);
      if (length > 2 * this.editor.pixel) this.editor.socket.send(message);
      return;
    }
    this.drag = null;
    this.upSelect(e, drag);
  }

  cancel() {
    this.editor.holdTransform(false);
    this.drag = null;
    this.polyline = null;
    this.editor.clearPreview();
    this.drawOverlay();
  }

  inkMessage(commit) {
    return { op: "ink", samples: this.drag.samples, stroke: this.strokeName(), width: this.width(),
      tolerance: 0.8 * this.editor.pixel, render_tolerance: 0.5 * this.editor.pixel, pen: this.drag.pen, commit };
  }

  drawTrail() {
    const o = this.editor.overlay;
    o.replaceChildren();
    const pts = this.drag.samples.map((s) => `${s[0].toFixed(2)},${s[1].toFixed(2)}`).join(" ");
    el("polyline", { points: pts, class: "trail", "stroke-width": this.editor.pixel }, o);
    if (this.drag.snapped) {
      const s = this.drag.samples[0];
      el("circle", { cx: s[0], cy: s[1], r: 6 * this.editor.pixel, class: "snap", "stroke-width": 1.5 * this.editor.pixel }, o);
    }
  }

  // -- polyline ---------------------------------------------------------------
  polylineItem(points) {
    const d = points.map((p, i) => `${i ? "L" : "M"} ${p[0].toFixed(2)} ${p[1].toFixed(2)}`).join(" ");
    return { type: "application", stroke: this.strokeName(), path: d, width: this.width() };
  }

  previewPolyline(cursor) {
    const pts = [...this.polyline.points, cursor];
    const o = this.editor.overlay;
    o.replaceChildren();
    el("polyline", { points: pts.map((p) => p.join(",")).join(" "), class: "trail", "stroke-width": this.editor.pixel }, o);
    const distinct = pts.filter((p, i) => !i || Math.hypot(p[0] - pts[i - 1][0], p[1] - pts[i - 1][1]) > 1e-6);
    if (distinct.length >= 2) this.editor.preview(null, this.polylineItem(distinct));
  }

  finishPolyline() {
    const line = this.polyline;
    this.polyline = null;
    this.editor.clearPreview();
    this.editor.overlay.replaceChildren();
    if (!line) return;
    const pts = line.points.filter((p, i) => !i || Math.hypot(p[0] - line.points[i - 1][0], p[1] - line.points[i - 1][1]) > 1e-6);
    if (pts.length >= 2) this.editor.change({ kind: "add", items: [this.polylineItem(pts)] });
  }

  // -- select -----------------------------------------------------------------
  downSelect(e, p) {
    const ed = this.editor;
    const role = e.target.dataset?.role;
    ed.svg.setPointerCapture(e.pointerId);
    if (role === "point" || role === "width") {
      const index = ed.selected()[0];
      const item = this.state.items[index];
      const paths = this.state.paths[index] ? clonePaths(this.state.paths[index]) : null;
      const pointsPath = !paths && item.path && item.path.points ? structuredClone(item.path.points) : null;
      this.drag = { kind: role, index, item, paths, pointsPath, last: p,
        point: role === "point" ? Number(e.target.dataset.point) : null };
      return;
    }
    const hit = e.target.closest?.("[data-item]");
    const index = hit ? Number(hit.dataset.item) : this.near(p);
    if (index !== null) {
      if (e.shiftKey || e.ctrlKey || e.metaKey) ed.toggle(index);
      else if (!ed.selection.has(index)) ed.select([index]);
      this.drag = { kind: "move", start: p, dx: 0, dy: 0, moved: false };
      return;
    }
    if (!e.shiftKey) ed.select([]);
    this.drag = { kind: "marquee", start: p, end: p, add: e.shiftKey };
  }

  // The topmost application whose path passes within half its width (at least
  // four pixels) of p: strokes with gaps between their parts are still hit.
  near(p) {
    const items = this.state.items;
    for (let i = items.length - 1; i >= 0; i--) {
      const item = items[i], paths = this.state.paths[i];
      if (item.type !== "application" || !paths) continue;
      const reach = Math.max(Math.abs(item.width ?? 10) / 2, 4 * this.editor.pixel);
      if (distanceToPath(paths, p) <= reach) return i;
    }
    return null;
  }

  moveSelect(e, p) {
    const ed = this.editor;
    const drag = this.drag;
    if (drag.kind === "move") {
      drag.dx = p[0] - drag.start[0];
      drag.dy = p[1] - drag.start[1];
      drag.moved = drag.moved || Math.hypot(drag.dx, drag.dy) > 2 * ed.pixel;
      for (const i of ed.selection) ed.items.group(i)?.setAttribute("transform", `translate(${drag.dx} ${drag.dy})`);
      this.drawOverlay(drag.dx, drag.dy);
    } else if (drag.kind === "marquee") {
      drag.end = p;
      this.drawOverlay();
      const [x0, y0, x1, y1] = box(drag.start, drag.end);
      el("rect", { x: x0, y: y0, width: x1 - x0, height: y1 - y0, class: "marquee", "stroke-width": ed.pixel }, ed.overlay);
    } else if (drag.kind === "point" || drag.kind === "width") {
      if (!drag.raw) this.editSelect(drag, p);
      // on raw input the overlay is drawn with the preview it belongs to (one frame
      // shows both, and no frame's work competes with the engine meanwhile), unless
      // that preview is later than a frame interval
      const waiting = drag.unshown !== undefined && drag.unshown !== null;
      const late = drag.raw && waiting && performance.now() - drag.unshown > OVERLAY_WAIT_MS;
      if (late) this.lateOverlays += 1;  // counted: the page's tests tell these apart
      if (!drag.raw || late) this.overlayDrag(drag);
    }
  }

  // The dragged node, handle or width arrow moved to p, and its picture asked for.
  editSelect(drag, p) {
    const ed = this.editor;
    if (drag.kind === "point") {
      const dx = p[0] - drag.last[0], dy = p[1] - drag.last[1];
      if (!dx && !dy) return;
      drag.last = p;
      if (drag.paths) editPoints(drag.paths)[drag.point].move(dx, dy);
      else if (drag.pointsPath) { drag.pointsPath[drag.point][0] += dx; drag.pointsPath[drag.point][1] += dy; }
      drag.item = this.withPath(drag.item, drag);
    } else {
      const ends = pathEnds(drag.item, drag.paths);
      const t = ends.tangent, n = [-t[1], t[0]];
      let v = [p[0] - ends.start[0], p[1] - ends.start[1]];
      if (v[0] * n[0] + v[1] * n[1] < 0) v = [-v[0], -v[1]];
      const along = v[0] * t[0] + v[1] * t[1], across = v[0] * n[0] + v[1] * n[1];
      const shear = Math.max(-85, Math.min(85, Math.atan2(along, across) * 180 / Math.PI));
      const width = Math.max(0.1, 2 * Math.hypot(v[0], v[1]));
      drag.item = { ...drag.item, width: Math.round(width * 100) / 100, shear: Math.round(shear * 10) / 10 };
    }
    drag.unshown ??= performance.now();  // the first change the overlay does not show yet
    ed.preview(drag.index, drag.item);
  }

  withPath(item, drag) {
    if (drag.paths) {
      const d = pathData(drag.paths);
      return item.type === "application" ? { ...item, path: d } : { ...item, d };
    }
    return { ...item, path: { ...item.path, points: drag.pointsPath.map((q) => [Math.round(q[0] * 1000) / 1000, Math.round(q[1] * 1000) / 1000]) } };
  }

  upSelect(e, drag) {
    const ed = this.editor;
    if (drag.kind === "move") {
      if (!drag.moved) { this.drawOverlay(); return; }
      const items = {};
      for (const i of ed.selection) items[i] = movedItem(this.state.items[i], this.state.paths[i], drag.dx, drag.dy);
      ed.change({ kind: "replace", items });
    } else if (drag.kind === "marquee") {
      const [x0, y0, x1, y1] = box(drag.start, drag.end);
      const hits = [];
      this.state.items.forEach((_, i) => {
        const b = ed.items.bbox(i);
        if (b && b[0] <= x1 && b[2] >= x0 && b[1] <= y1 && b[3] >= y0) hits.push(i);
      });
      if (x1 - x0 > ed.pixel || y1 - y0 > ed.pixel) ed.select(hits, drag.add);
      else this.drawOverlay();
    } else if ((drag.kind === "point" || drag.kind === "width") && drag.item !== this.state.items[drag.index]) {
      ed.change({ kind: "replace", items: { [drag.index]: drag.item } });
    }
  }

  // -- overlay ----------------------------------------------------------------
  // The overlay of a node, handle or width drag at the drag's current geometry.
  overlayDrag(drag) {
    drag.unshown = null;
    this.drawOverlay(0, 0, drag);
    this.editor.pointerStatus.show();
  }

  // The preview `entry` of item `index` was drawn: a node, handle or width drag of that
  // item takes its bounding box (its selection box follows the picture shown), and on
  // raw input its overlay goes with it.
  previewShown(index, entry) {
    const drag = this.drag;
    if (!drag || (drag.kind !== "point" && drag.kind !== "width") || index !== drag.index) return;
    drag.bbox = entry.error ? null : entry.bbox;
    if (drag.raw) this.overlayDrag(drag);
  }

  // During a node drag the overlay keeps its elements and only their changed
  // attributes are set (a few nodes move; rebuilding all of them cost a frame ~1 ms).
  drawOverlay(dx = 0, dy = 0, live = null) {
    if (this.drag && this.drag.kind === "pen") return;
    const ed = this.editor;
    if (live && !ed.define?.active) {
      const specs = [];
      this.drawEditPoints(dx, dy, live, specs);
      syncChildren(ed.overlay, specs);
      return;
    }
    ed.overlay.replaceChildren();
    this.drawEditPoints(dx, dy, live, ed.overlay);
    ed.define?.drawGuides();
  }

  // Selection boxes; with one item selected, its nodes, handles and width arrow.
  drawEditPoints(dx, dy, live, o) {
    const ed = this.editor;
    if (!this.state || this.tool !== "select") return;
    const px = ed.pixel;
    for (const i of ed.selection) {
      const b = (live && i === live.index && live.bbox) || ed.items.bbox(i);
      if (!b) continue;
      el("rect", { x: b[0] + dx - 3 * px, y: b[1] + dy - 3 * px, width: b[2] - b[0] + 6 * px,
        height: b[3] - b[1] + 6 * px, class: "sel-box", "stroke-width": px }, o);
    }
    if (ed.selection.size !== 1 || dx || dy) return;
    const index = ed.selected()[0];
    const item = live ? live.item : this.state.items[index];
    if (!item) return;
    const paths = live ? live.paths : this.state.paths[index];
    if (paths) {
      el("path", { d: pathData(paths), class: "path-line", "stroke-width": px }, o);
      editPoints(paths).forEach((pt, k) => {
        const [x, y] = pt.get();
        if (pt.kind === "handle") {
          const [ax, ay] = pt.anchor();
          el("line", { x1: ax, y1: ay, x2: x, y2: y, class: "handle-line", "stroke-width": px }, o);
          el("circle", { cx: x, cy: y, r: 3.5 * px, class: "handle", "stroke-width": px, "data-role": "point", "data-point": k, "data-testid": `handle:${k}` }, o);
        } else {
          el("rect", { x: x - 4 * px, y: y - 4 * px, width: 8 * px, height: 8 * px, class: "node", "stroke-width": 1.5 * px, "data-role": "point", "data-point": k, "data-testid": `node:${k}` }, o);
        }
      });
    } else if (item.path && item.path.points) {
      const pts = live ? live.pointsPath : item.path.points;
      el("polyline", { points: pts.map((q) => q.join(",")).join(" "), class: "path-line", "stroke-width": px }, o);
      pts.forEach((q, k) => el("rect", { x: q[0] - 4 * px, y: q[1] - 4 * px, width: 8 * px, height: 8 * px, class: "node", "stroke-width": 1.5 * px, "data-role": "point", "data-point": k, "data-testid": `node:${k}` }, o));
    }
    if (item.type === "application") this.drawWidthArrow(item, paths, o, px);
  }

  drawWidthArrow(item, paths, o, px) {
    const ends = pathEnds(item, paths);
    if (!ends) return;
    const t = ends.tangent, n = [-t[1], t[0]];
    const shear = (item.shear || 0) * Math.PI / 180;
    const half = (item.width ?? 24) / 2;
    const dir = [Math.cos(shear) * n[0] + Math.sin(shear) * t[0], Math.cos(shear) * n[1] + Math.sin(shear) * t[1]];
    const [sx, sy] = ends.start;
    const tip = [sx + half * dir[0], sy + half * dir[1]];
    const base = [sx - half * dir[0], sy - half * dir[1]];
    el("line", { x1: base[0], y1: base[1], x2: tip[0], y2: tip[1], class: "width-arrow", "stroke-width": 2 * px }, o);
    // arrowheads at both ends, eight pixels long
    for (const [p, s] of [[tip, 1], [base, -1]]) {
      const back = [p[0] - s * 8 * px * dir[0], p[1] - s * 8 * px * dir[1]];
      const side = [-dir[1] * 4 * px, dir[0] * 4 * px];
      el("path", { d: `M ${p[0]} ${p[1]} L ${back[0] + side[0]} ${back[1] + side[1]} L ${back[0] - side[0]} ${back[1] - side[1]} Z`, class: "width-head" }, o);
    }
    el("circle", { cx: tip[0], cy: tip[1], r: 6 * px, class: "width-tip", "stroke-width": 1.5 * px, "data-role": "width", "data-testid": "width-arrow" }, o);
  }

  // -- keyboard ---------------------------------------------------------------
  key(e) {
    if (typing(e.target)) return;
    const ed = this.editor;
    const mod = e.ctrlKey || e.metaKey;
    const k = e.key.toLowerCase();
    if (mod && k === "z") { e.preventDefault(); if (e.shiftKey) ed.redo(); else ed.undo(); return; }
    if (mod && k === "y") { e.preventDefault(); ed.redo(); return; }
    if (mod && k === "a") { e.preventDefault(); this.use("select"); ed.select(this.state.items.map((_, i) => i)); return; }
    if (mod) return;
    if (k === "enter" && this.polyline) { this.finishPolyline(); return; }
    if (k === "escape") { this.cancel(); ed.select([]); return; }
    if (k === "v") this.use("select");
    else if (k === "p") this.use("pen");
    else if (k === "l") this.use("polyline");
    else if (k === "delete" || k === "backspace") {
      if (ed.selection.size) { ed.change({ kind: "delete", indices: ed.selected() }); ed.select([]); }
    } else if (e.key === "]" || e.key === "}") this.order(e.shiftKey || e.key === "}" ? "front" : "forward");
    else if (e.key === "[" || e.key === "{") this.order(e.shiftKey || e.key === "{" ? "back" : "backward");
    else if (k === "0") ed.fit();
    else if (k === "+" || k === "=") ed.setZoom(ed.zoom * 1.25);
    else if (k === "-") ed.setZoom(ed.zoom / 1.25);
  }

  order(to) {
    const ed = this.editor;
    if (!ed.selection.size) return;
    const chosen = ed.selected();
    const n = this.state.items.length;
    ed.change({ kind: "order", indices: chosen, to });
    // the moved items keep their selection at their new places
    let next;
    if (to === "front") next = chosen.map((_, k) => n - chosen.length + k);
    else if (to === "back") next = chosen.map((_, k) => k);
    else next = chosen.map((i) => Math.min(n - 1, Math.max(0, i + (to === "forward" ? 1 : -1))));
    ed.select(next);
  }
}

function box(a, b) {
  return [Math.min(a[0], b[0]), Math.min(a[1], b[1]), Math.max(a[0], b[0]), Math.max(a[1], b[1])];
}
