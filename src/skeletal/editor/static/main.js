// The editor page: document state from the server, the canvas, tools and panels.

import { Socket } from "./socket.js";
import { ItemsView, fillGroup, el } from "./view.js";
import { Tools } from "./tools.js";
import { Palette, Inspector, DefinePanel, log } from "./panels.js";

const $ = (id) => document.getElementById(id);

class Editor {
  constructor() {
    this.svg = $("canvas");
    this.items = new ItemsView($("items"));
    this.previewLayer = $("preview");
    this.overlay = $("overlay");
    this.state = null;
    this.selection = new Set();
    this.zoom = 1;
    this.stroke = null;
    this.previewIndex = null;
    this.listeners = [];
    this.pointerStatus = new PointerStatus($("status-pointer"));
    this.socket = new Socket({
      state: (m) => this.onState(m),
      render: (h, c) => this.onRender(h, c),
      preview: (h, c) => this.onPreview(h, c),
      error: (m) => log(m.message, "error"),
      added: (m) => this.select([m.index], false),
      closed: () => this.onClosed(),
    });
    this.tools = new Tools(this);
    this.palette = new Palette(this);
    this.inspector = new Inspector(this);
    this.define = new DefinePanel(this);
    $("undo").onclick = () => this.undo();
    $("redo").onclick = () => this.redo();
    $("stage").addEventListener("wheel", (e) => this.onWheel(e), { passive: false });
    window.addEventListener("resize", () => this.fit());
    $("stage").addEventListener("scroll", () => this.transformChanged(), { passive: true });
  }

  // -- server messages ------------------------------------------------------
  onState(m) {
    const first = this.state === null;
    this.state = m;
    const { width, height, background } = m.canvas;
    this.svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
    $("page").setAttribute("width", width);
    $("page").setAttribute("height", height);
    if (background) $("page").style.fill = background;
    if (first) this.fit();
    $("undo").disabled = !m.canUndo || m.readonly;
    $("redo").disabled = !m.canRedo || m.readonly;
    document.body.classList.toggle("readonly", m.readonly);
    const banner = $("banner");
    banner.hidden = !m.errors.length;
    banner.textContent = m.errors.map((e) => `skeletal: error: ${e}`).join("\n")
      + (m.readonly ? "\nThe document is open read-only; fix it and reopen." : "");
    $("status-file").textContent = m.file;
    const save = $("status-save");
    save.className = m.readonly ? "readonly" : m.saved ? "saved" : "";
    save.textContent = m.readonly ? "read-only" : m.saved ? (m.revision ? `saved · ${m.revision} change${m.revision > 1 ? "s" : ""}` : "saved")
      : "new document: created on the first change";
    save.dataset.revision = String(m.revision);
    for (const i of [...this.selection]) if (i >= m.items.length) this.selection.delete(i);
    this.palette.update(m.palette);
  }

  onRender(header) {
    this.items.receive(header, arguments[1]);
    this.previewLayer.replaceChildren();
    this.previewIndex = null;
    this.svg.dataset.revision = String(header.revision);
    this.emit("render");
    this.refresh();
  }

  // A preview is drawn as soon as it arrives (the next frame shows it): building its
  // path data while the page waits for that frame keeps it out of the frame's work.
  // Answers to requests made before clearPreview are dropped.
  onPreview(header, coords) {
    if (header.seq < (this.previewFloor || 0)) return;
    const entry = header.items[0];
    this.pointerStatus.failed(entry.error);
    let g = this.previewLayer.firstChild;
    if (!g) g = el("g", { "data-testid": "preview" }, this.previewLayer);
    fillGroup(g, entry, coords);
    this.previewIndex = header.index;
    if (header.index !== null && header.index !== undefined) {
      const own = this.items.group(header.index);
      if (own && own.style.display !== "none") own.style.display = "none";
    }
    this.tools.previewShown(header.index, entry);
    this.lastPreview = header;
    this.emit("preview", header);
  }

  onClosed() {
    const banner = $("banner");
    banner.hidden = false;
    banner.textContent = "The connection to skeletal edit was lost; every change made before it is saved in the file.";
  }

  emit(name, data) {
    for (const [n, fn] of this.listeners) if (n === name) fn(data);
  }

  on(name, fn) {
    this.listeners.push([name, fn]);
  }

  // -- requests -------------------------------------------------------------
  change(change) {
    if (this.state.readonly) return;
    this.socket.send({ op: "change", change });
  }

  // A live preview is drawn within half a screen pixel; what is kept, within the
  // document's tolerance.
  preview(index, item) {
    this.socket.request("preview", { op: "preview", index, item, render_tolerance: 0.5 * this.pixel });
  }

  clearPreview() {
    this.socket.cancel("preview");
    this.socket.cancel("ink");
    this.previewFloor = this.socket.seq + 1;
    this.pointerStatus.failed(null);
    this.previewLayer.replaceChildren();
    if (this.previewIndex !== null && this.previewIndex !== undefined) {
      const own = this.items.group(this.previewIndex);
      if (own) own.style.display = "";
    }
    this.previewIndex = null;
  }

  undo() { if (!this.state.readonly) this.socket.send({ op: "undo" }); }
  redo() { if (!this.state.readonly) this.socket.send({ op: "redo" }); }

  // -- selection ------------------------------------------------------------
  select(indices, add = false) {
    if (!add) this.selection.clear();
    for (const i of indices) this.selection.add(i);
    this.refresh();
  }

  toggle(index) {
    if (this.selection.has(index)) this.selection.delete(index); else this.selection.add(index);
    this.refresh();
  }

  selected() {
    return [...this.selection].sort((a, b) => a - b);
  }

  refresh() {
    this.tools.drawOverlay();
    this.inspector.update();
    this.define.update();
    $("make-stroke").disabled = !this.selection.size || this.state?.readonly;
  }

  // -- view -----------------------------------------------------------------
  toPage(event) {
    const m = this.held || this.svg.getScreenCTM().inverse();
    const p = new DOMPoint(event.clientX, event.clientY).matrixTransform(m);
    return [p.x, p.y];
  }

  // While the pointer is down the screen → page transform is read once, not per event:
  // reading it right after a preview was drawn would force that preview's style and
  // layout at once, in the input handler. Zooming or scrolling reads it again.
  holdTransform(on) {
    this.held = on ? this.svg.getScreenCTM().inverse() : null;
  }

  transformChanged() {
    if (this.held) this.holdTransform(true);
  }

  setZoom(zoom) {
    const { width, height } = this.state.canvas;
    this.zoom = Math.min(Math.max(zoom, 0.05), 40);
    this.svg.style.width = `${width * this.zoom}px`;
    this.svg.style.height = `${height * this.zoom}px`;
    $("status-zoom").textContent = `${Math.round(this.zoom * 100)} %`;
    this.transformChanged();
    this.tools.drawOverlay();
  }

  fit() {
    if (!this.state) return;
    const stage = $("stage");
    const { width, height } = this.state.canvas;
    this.setZoom(Math.min((stage.clientWidth - 80) / width, (stage.clientHeight - 80) / height));
  }

  onWheel(e) {
    if (!e.ctrlKey && !e.metaKey) return;
    e.preventDefault();
    this.setZoom(this.zoom * Math.exp(-e.deltaY * 0.002));
  }

  // One screen pixel in page units.
  get pixel() {
    return 1 / this.zoom;
  }
}

// The status bar's pointer field: the pointer's page position, or in its place the
// error of the last preview. Its text is written only when it changes (each write
// costs the page a frame's style, layout and paint).
class PointerStatus {
  constructor(element) {
    element.replaceChildren();
    this.text = element.appendChild(document.createTextNode(""));
    this.position = "";
    this.error = "";
  }

  show() {
    const text = this.error || this.position;
    if (this.text.data !== text) this.text.data = text;
  }

  // The pointer at page point p; with `later`, shown at the next show() (a node drag
  // shows it with the preview it belongs to).
  at(p, later = false) {
    this.position = `${p[0].toFixed(1)}, ${p[1].toFixed(1)}`;
    if (!later) this.show();
  }

  // The last preview's error (null or "" when it had none).
  failed(error) {
    const e = error || "";
    if (e === this.error) return;
    this.error = e;
    this.show();
  }
}

window.editor = new Editor();
