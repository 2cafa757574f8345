// The side panels: the palette, the inspector, the stroke-definition panel, the
// message log, and SVG import (file picker and drag-and-drop).

import { el } from "./view.js";

const $ = (id) => document.getElementById(id);

export function log(text, kind = "info") {
  const li = document.createElement("li");
  li.className = kind;
  li.textContent = text;
  const list = $("log");
  list.prepend(li);
  while (list.children.length > 40) list.lastChild.remove();
}

function h(tag, props = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === "dataset") Object.assign(node.dataset, v);
    else if (k in node && k !== "list") node[k] = v;
    else node.setAttribute(k, v);
  }
  for (const c of children) node.append(c);
  return node;
}

// -- palette --------------------------------------------------------------------

export class Palette {
  constructor(editor) {
    this.editor = editor;
    this.signature = "";
    this.revision = -1;
  }

  update(entries) {
    const ed = this.editor;
    const signature = JSON.stringify(entries.map((e) => e.name));
    if (signature === this.signature && ed.state.revision === this.revision) return this.mark();
    this.signature = signature;
    this.revision = ed.state.revision;
    const box = $("palette");
    box.replaceChildren();
    let section = null;
    for (const entry of entries) {
      const kind = entry.library ? "Library" : "Document";
      if (kind !== section) {
        box.append(h("div", { className: "palette-section" }, kind));
        section = kind;
      }
      const img = h("img", { alt: "",
        src: `/thumbnail?stroke=${encodeURIComponent(entry.name)}&r=${entry.library ? 0 : ed.state.revision}` });
      const label = h("span", { className: "name" }, entry.title);
      if (entry.library) label.append(" ", h("small", {}, entry.name.slice(8)));
      const button = h("button", { className: "swatch", title: entry.description || entry.name,
        dataset: { testid: `stroke:${entry.name}`, stroke: entry.name } }, img, label);
      button.onclick = () => this.pick(entry.name);
      box.append(button);
    }
    if (!ed.stroke) ed.stroke = entries.find((e) => e.name === "library:tapered-ink")?.name || entries[0]?.name;
    this.mark();
  }

  mark() {
    for (const b of document.querySelectorAll(".swatch")) b.classList.toggle("active", b.dataset.stroke === this.editor.stroke);
  }

  // Pick the stroke for drawing; selected applications take it too.
  pick(name) {
    const ed = this.editor;
    ed.stroke = name;
    this.mark();
    const items = {};
    for (const i of ed.selection) {
      const item = ed.state.items[i];
      if (item.type === "application" && item.stroke !== name) items[i] = { ...item, stroke: name };
    }
    if (Object.keys(items).length && ed.tools.tool === "select") ed.change({ kind: "replace", items });
  }
}

// -- inspector ------------------------------------------------------------------

const APPLICATION_FIELDS = [
  ["width", "number", "page units (default: the stroke's thickness)"],
  ["shear", "number", "degrees"],
  ["style", ["sausage", "ribbon"]],
  ["joint", ["mitre", "bevel", "round"]],
  ["mitre_limit", "number", "mitre length / width before bevelling"],
  ["width_profile", "json", "[[u, factor], ...]"],
  ["shear_profile", "json", "[[u, degrees], ...]"],
  ["reference_points", "json", "[[r, R], ...]"],
];
const SHAPE_FIELDS = [
  ["fill", "text", "colour or none"],
  ["stroke", "text", "colour"],
  ["stroke_width", "number", "page units"],
  ["opacity", "number", "0 to 1"],
];

export class Inspector {
  constructor(editor) {
    this.editor = editor;
  }

  update() {
    const ed = this.editor;
    const box = $("inspector");
    box.replaceChildren();
    if (!ed.state) return;
    const chosen = ed.selected();
    if (chosen.length !== 1) {
      box.append(h("p", { className: "hint" }, chosen.length
        ? `${chosen.length} items selected. ] / [ move them up / down, Delete removes them.`
        : "Select an item to see its parameters."));
      if (chosen.length) this.orderButtons(box);
      return;
    }
    const index = chosen[0];
    const item = ed.state.items[index];
    if (!item) return;
    box.append(h("div", { className: "inspector-head" }, `Item ${index} `, h("small", {}, item.type === "application" ? `application of ${item.stroke}` : item.type)));
    const error = ed.items.error(index);
    if (error) box.append(h("p", { className: "hint" }, error));
    const fields = item.type === "application" ? APPLICATION_FIELDS : SHAPE_FIELDS;
    for (const [key, kind, hint] of fields) box.append(this.field(index, item, key, kind, hint));
    const definition = item.type === "application" && ed.state.definitions[item.stroke];
    if (definition && !definition.svg) this.definitionFields(box, item.stroke, definition);
    this.orderButtons(box);
  }

  // Editing the definition changes every application of it (global alteration).
  definitionFields(box, name, definition) {
    box.append(h("div", { className: "inspector-head" }, "Stroke ", h("small", {}, `${name}: every application changes`)));
    for (const [key, kind, hint] of [["thickness", "number", "auto: full lateral extent"], ["backbone", "json", "[[x0, y0], [x1, y1]]"], ["anchors", "json", '{"ID": {"at": "start"}}']]) {
      const input = kind === "json"
        ? h("textarea", { placeholder: hint, value: definition[key] === undefined ? "" : JSON.stringify(definition[key]) })
        : h("input", { type: "number", step: "any", placeholder: hint, value: definition[key] ?? "" });
      input.dataset.testid = `definition:${key}`;
      input.onchange = () => {
        let value = null;
        try {
          if (input.value.trim() !== "") value = kind === "json" ? JSON.parse(input.value) : Number(input.value);
        } catch (err) { log(`${key}: expected JSON, ${err.message}`, "error"); return; }
        this.editor.change({ kind: "stroke", name, set: { [key]: value } });
      };
      box.append(h("div", { className: "field" }, h("label", { title: hint }, key), input));
    }
  }

  orderButtons(box) {
    const tools = this.editor.tools;
    const row = h("div", { className: "row" });
    for (const [label, to] of [["To front", "front"], ["Forward", "forward"], ["Backward", "backward"], ["To back", "back"]]) {
      const b = h("button", { dataset: { testid: `order:${to}` } }, label);
      b.onclick = () => tools.order(to);
      row.append(b);
    }
    const del = h("button", { dataset: { testid: "delete" } }, "Delete");
    del.onclick = () => { this.editor.change({ kind: "delete", indices: this.editor.selected() }); this.editor.select([]); };
    row.append(del);
    box.append(row);
  }

  field(index, item, key, kind, hint = "") {
    const id = `field-${key}`;
    let input;
    const value = item[key];
    if (Array.isArray(kind)) {
      input = h("select", { id });
      for (const option of kind) input.append(h("option", { value: option }, option));
      input.value = value ?? kind[0];
    } else if (kind === "json") {
      input = h("textarea", { id, placeholder: hint, value: value === undefined ? "" : JSON.stringify(value) });
    } else {
      input = h("input", { id, type: kind === "number" ? "number" : "text", step: "any", placeholder: hint,
        value: value === undefined || value === null ? "" : String(value) });
    }
    input.dataset.testid = `inspector:${key}`;
    input.title = hint;
    input.onchange = () => this.commit(index, item, key, kind, input.value);
    return h("div", { className: "field" }, h("label", { htmlFor: id, title: hint }, key.replace("_", " ")), input);
  }

  commit(index, item, key, kind, text) {
    const next = { ...item };
    text = text.trim();
    try {
      if (text === "") delete next[key];
      else if (kind === "number") next[key] = Number(text);
      else if (kind === "json") next[key] = JSON.parse(text);
      else next[key] = text;
    } catch (err) {
      log(`${key}: expected JSON, ${err.message}`, "error");
      return;
    }
    this.editor.change({ kind: "replace", items: { [index]: next } });
  }
}

// -- stroke definition ----------------------------------------------------------

export class DefinePanel {
  constructor(editor) {
    this.editor = editor;
    this.active = null;
    $("make-stroke").onclick = () => this.open();
    $("import").onclick = () => $("import-file").click();
    $("import-file").onchange = (e) => { for (const f of e.target.files) importSvg(f); e.target.value = ""; };
    const stage = $("stage");
    stage.addEventListener("dragover", (e) => { e.preventDefault(); $("drop-hint").hidden = false; });
    stage.addEventListener("dragleave", () => { $("drop-hint").hidden = true; });
    stage.addEventListener("drop", (e) => {
      e.preventDefault();
      $("drop-hint").hidden = true;
      for (const f of e.dataTransfer.files) importSvg(f);
    });
    editor.on("render", () => { if (this.active) this.close(); });
  }

  open() {
    const ed = this.editor;
    const chosen = ed.selected();
    if (!chosen.length) return;
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const i of chosen) {
      const b = ed.items.bbox(i);
      if (!b) continue;
      x0 = Math.min(x0, b[0]); y0 = Math.min(y0, b[1]); x1 = Math.max(x1, b[2]); y1 = Math.max(y1, b[3]);
    }
    if (!Number.isFinite(x0)) return;
    const names = new Set(ed.state.palette.map((e) => e.name));
    let k = 1;
    while (names.has(`stroke-${k}`)) k++;
    const mid = (y0 + y1) / 2;
    this.active = { indices: chosen, backbone: [[x0, mid], [x1, mid]], name: `stroke-${k}` };
    this.update();
  }

  close() {
    this.active = null;
    $("define").hidden = true;
    this.drawGuides();
  }

  update() {
    const box = $("define");
    const a = this.active;
    if (!a) { box.hidden = true; return; }
    box.hidden = false;
    box.replaceChildren(h("div", { className: "inspector-head" }, "Make stroke ",
      h("small", {}, `from ${a.indices.length} item${a.indices.length > 1 ? "s" : ""}`)));
    const name = h("input", { type: "text", value: a.name, dataset: { testid: "define:name" } });
    name.oninput = () => { a.name = name.value; };
    box.append(h("div", { className: "field" }, h("label", {}, "name"), name));
    const coords = a.backbone.flat().map((v) => Math.round(v * 100) / 100).join(", ");
    const bb = h("input", { type: "text", value: coords, title: "x0, y0, x1, y1 (page units); or drag the red line's ends", dataset: { testid: "define:backbone" } });
    this.backboneInput = bb;
    bb.onchange = () => {
      const v = bb.value.split(/[ ,]+/).map(Number);
      if (v.length === 4 && v.every(Number.isFinite)) { a.backbone = [[v[0], v[1]], [v[2], v[3]]]; this.drawGuides(); }
    };
    box.append(h("div", { className: "field" }, h("label", {}, "backbone"), bb));
    const th = h("input", { type: "number", step: "any", placeholder: "auto: full lateral extent", value: a.thickness ?? "",
      title: "page units; or drag the green handle", dataset: { testid: "define:thickness" } });
    this.thicknessInput = th;
    th.onchange = () => { a.thickness = th.value === "" ? null : Number(th.value); this.drawGuides(); };
    box.append(h("div", { className: "field" }, h("label", {}, "thickness"), th));
    a.anchors = a.anchors || {};
    for (const i of a.indices) box.append(this.anchorField(i));
    const row = h("div", { className: "row" });
    const ok = h("button", { className: "primary", dataset: { testid: "define:create" } }, "Create stroke");
    ok.onclick = () => this.create();
    const cancel = h("button", {}, "Cancel");
    cancel.onclick = () => this.close();
    row.append(ok, cancel);
    box.append(row, h("p", { className: "hint" }, "The items become the flesh. Drag the ends of the red line to draw the backbone (from its start to its end), the green handle to set the thickness."));
    this.drawGuides();
  }

  // Where item i is anchored: nowhere, start, middle, end or a fraction of the
  // backbone, rigid or not (a rigid part turns with the path but never bends).
  anchorField(i) {
    const a = this.active;
    const item = this.editor.state.items[i];
    const disabled = item.type === "application";
    const place = h("select", { dataset: { testid: `define:anchor:${i}` }, disabled,
      title: disabled ? "applications inside a flesh cannot be anchored" : "where the shape is anchored" });
    for (const o of ["none", "start", "middle", "end", "fraction"]) {
      place.append(h("option", { value: o }, o === "none" ? "not anchored" : o === "fraction" ? "fraction…" : o));
    }
    const fraction = h("input", { type: "number", min: "0", max: "1", step: "0.05", value: "0.5", disabled: true,
      title: "fraction of the backbone, 0 (start) to 1 (end)", dataset: { testid: `define:fraction:${i}` } });
    const rigid = h("input", { type: "checkbox", disabled: true, dataset: { testid: `define:rigid:${i}` } });
    const given = a.anchors[i];
    if (given !== undefined) {  // the panel is redrawn: show what was chosen
      const at = typeof given === "object" ? given.at : given;
      place.value = typeof at === "number" ? "fraction" : at;
      if (typeof at === "number") fraction.value = String(at);
      rigid.checked = typeof given === "object" && given.rigid;
      fraction.disabled = place.value !== "fraction";
      rigid.disabled = false;
    }
    const set = () => {
      fraction.disabled = place.value !== "fraction";
      rigid.disabled = place.value === "none";
      if (place.value === "none") { delete a.anchors[i]; return; }
      const f = Math.min(1, Math.max(0, Number(fraction.value)));
      const at = place.value === "fraction" ? (Number.isFinite(f) ? f : 0.5) : place.value;
      a.anchors[i] = rigid.checked ? { at, rigid: true } : at;
    };
    place.onchange = set;
    fraction.onchange = set;
    rigid.onchange = set;
    return h("div", { className: "field anchor" }, h("label", { title: item.type }, `item ${i} anchor`),
      h("span", { className: "anchor-controls" }, place, fraction,
        h("label", { className: "check", title: "the part turns with the path but never bends" }, rigid, " rigid")));
  }

  drawGuides() {
    const o = this.editor.overlay;
    for (const g of o.querySelectorAll(".define-guide")) g.remove();
    const a = this.active;
    if (!a) return;
    const px = this.editor.pixel;
    const [[x0, y0], [x1, y1]] = a.backbone;
    const g = el("g", { class: "define-guide" }, o);
    el("line", { x1: x0, y1: y0, x2: x1, y2: y1, class: "backbone", "stroke-width": 2 * px }, g);
    const [nx, ny] = this.normal();
    const half = (a.thickness || this.extent()) / 2;
    el("line", { x1: x0 - nx * half, y1: y0 - ny * half, x2: x0 + nx * half, y2: y0 + ny * half,
      class: a.thickness ? "thickness-line" : "thickness-line auto", "stroke-width": 2 * px }, g);
    const handle = (x, y, guide, cls) => el("circle", { cx: x, cy: y, r: 5 * px, class: `guide-handle ${cls}`,
      "stroke-width": 1.5 * px, "data-guide": guide, "data-testid": `define:guide:${guide}` }, g);
    handle(x0, y0, "start", "backbone-end");
    handle(x1, y1, "end", "backbone-end");
    handle(x0 + nx * half, y0 + ny * half, "thickness", "thickness-end");
  }

  // The backbone's unit normal (to the left of start → end on the page).
  normal() {
    const [[x0, y0], [x1, y1]] = this.active.backbone;
    const len = Math.hypot(x1 - x0, y1 - y0) || 1;
    return [-(y1 - y0) / len, (x1 - x0) / len];
  }

  // The selection's lateral extent across the backbone (the default thickness, shown dashed).
  extent() {
    const a = this.active;
    const [nx, ny] = this.normal();
    const [x0, y0] = a.backbone[0];
    let lo = 0, hi = 0;
    for (const i of a.indices) {
      const b = this.editor.items.bbox(i);
      if (!b) continue;
      for (const [x, y] of [[b[0], b[1]], [b[2], b[1]], [b[0], b[3]], [b[2], b[3]]]) {
        const d = (x - x0) * nx + (y - y0) * ny;
        lo = Math.min(lo, d); hi = Math.max(hi, d);
      }
    }
    return Math.max(2 * Math.max(-lo, hi), this.editor.pixel);
  }

  // A guide dragged to page point p: a backbone end, or the thickness handle
  // (twice its distance from the backbone's line).
  moveGuide(guide, p) {
    const a = this.active;
    if (!a) return;
    const round = (v) => Math.round(v * 100) / 100;
    if (guide === "start" || guide === "end") {
      const other = a.backbone[guide === "start" ? 1 : 0];
      if (Math.hypot(p[0] - other[0], p[1] - other[1]) < 2 * this.editor.pixel) return;
      a.backbone[guide === "start" ? 0 : 1] = [round(p[0]), round(p[1])];
      this.backboneInput.value = a.backbone.flat().join(", ");
    } else {
      const [x0, y0] = a.backbone[0];
      const [nx, ny] = this.normal();
      a.thickness = Math.max(round(2 * Math.abs((p[0] - x0) * nx + (p[1] - y0) * ny)), 0.01);
      this.thicknessInput.value = String(a.thickness);
    }
    this.drawGuides();
  }

  create() {
    const a = this.active;
    const message = { op: "define", name: a.name.trim(), indices: a.indices, backbone: a.backbone, anchors: a.anchors };
    if (a.thickness) message.thickness = a.thickness;
    this.editor.socket.send(message);
    this.editor.stroke = a.name.trim();
  }
}

export async function importSvg(file) {
  const name = file.name.replace(/\.svg$/i, "").replace(/[^A-Za-z0-9 _.-]+/g, "-").replace(/^[^A-Za-z]+/, "") || "imported";
  const response = await fetch(`/import?name=${encodeURIComponent(name)}`, { method: "POST", body: file,
    headers: { "content-type": "image/svg+xml" } });
  const result = await response.json().catch(() => ({ error: `import failed (${response.status})` }));
  if (!response.ok) { log(`${file.name}: ${result.error}`, "error"); return null; }
  log(`imported ${file.name} as stroke "${result.name}" (${result.file})`);
  for (const w of result.warnings) log(`${file.name}: ${w}`, "warning");
  window.editor.stroke = result.name;
  return result;
}
