// Drawing what the engine sends: one <g data-item="INDEX"> per item, built from
// float32 rings and the SVG writer's attributes for each shape.

import { num, ringsData } from "./pathdata.js";

export const SVG_NS = "http://www.w3.org/2000/svg";
const ATTR = /([\w:-]+)="([^"]*)"/g;

export function el(name, attrs = {}, parent = null) {
  if (Array.isArray(parent)) {  // a description, for syncChildren
    parent.push([name, attrs]);
    return null;
  }
  const node = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function dotsData(coords, first, count, radius) {
  const r = num(radius), d = num(2 * radius);
  const parts = [];
  for (let i = 0; i < count; i++) {
    const k = 2 * (first + i);
    parts.push(`M${num(coords[k] - radius)} ${num(coords[k + 1])}a${r} ${r} 0 1 0 ${d} 0a${r} ${r} 0 1 0 -${d} 0Z`);
  }
  return parts.join("");
}

// Make target's children the elements `specs` describes ([name, attrs] pairs, as
// el() takes them): where target already has those elements (same names and
// classes, in order) only the attributes that differ are set.
export function syncChildren(target, specs) {
  const old = target.children;
  const same = old.length === specs.length
    && specs.every(([name, attrs], i) => old[i].tagName === name && old[i].getAttribute("class") === (attrs.class ?? null));
  if (!same) {
    target.replaceChildren(...specs.map(([name, attrs]) => el(name, attrs)));
    return;
  }
  specs.forEach(([, attrs], i) => {
    const node = old[i];
    for (const k in attrs) {
      const v = String(attrs[k]);
      if (node.getAttribute(k) !== v) node.setAttribute(k, v);
    }
  });
}

function parseAttrs(text) {
  const out = [];
  for (const m of text.matchAll(ATTR)) out.push([m[1], m[2]]);
  return out;
}

// Fill group `g` with the shapes of one packed item. Path elements already in
// `g` are kept and given their new data (a live preview redraws one item many
// times a second); the rest are removed or added.
export function fillGroup(g, entry, coords) {
  const base = entry.base;
  const paths = [];
  let fragments = null;
  for (const shape of entry.shapes) {
    if (shape.kind === "svg") {
      const doc = new DOMParser().parseFromString(
        `<svg xmlns="${SVG_NS}" xmlns:xlink="http://www.w3.org/1999/xlink">${shape.svg}</svg>`,
        "image/svg+xml");
      fragments = fragments || [];
      fragments.push(...[...doc.documentElement.children].map((c) => document.importNode(c, true)));
      continue;
    }
    let d = "";
    if (shape.kind === "points") {
      for (const [first, count] of shape.rings) d += dotsData(coords, base + first, count, shape.radius);
    } else {
      d = ringsData(coords, base, shape.rings);
    }
    if (d) paths.push([d, shape.attrs]);
  }
  if (fragments || g.children.length !== paths.length
      || [...g.children].some((c, i) => c.tagName !== "path" || c.skeletalAttrs !== paths[i][1])) {
    g.replaceChildren(...(fragments || []));
    for (const [d, attrs] of paths) {
      const path = el("path", { d }, g);
      for (const [k, v] of parseAttrs(attrs)) path.setAttribute(k, v);
      path.skeletalAttrs = attrs;
    }
  } else {
    paths.forEach(([d], i) => g.children[i].setAttribute("d", d));
  }
  if (entry.error) g.dataset.error = entry.error; else delete g.dataset.error;
}

// The items layer: keeps packed pictures by key and the element of every index.
export class ItemsView {
  constructor(layer) {
    this.layer = layer;
    this.cache = new Map(); // key -> {entry, coords}
    this.order = [];
  }

  receive(header, coords) {
    for (const entry of header.items) this.cache.set(entry.key, { entry, coords });
    const old = [...this.layer.children];
    const byKey = new Map();
    for (const g of old) {
      if (!byKey.has(g.dataset.key)) byKey.set(g.dataset.key, []);
      byKey.get(g.dataset.key).push(g);
    }
    const groups = header.order.map((key, index) => {
      const reuse = byKey.get(key)?.shift();
      const g = reuse || el("g", { "data-key": key });
      if (!reuse) {
        const hit = this.cache.get(key);
        if (hit) fillGroup(g, hit.entry, hit.coords);
      }
      g.setAttribute("data-item", String(index));
      g.style.display = "";
      g.removeAttribute("transform");
      return g;
    });
    this.layer.replaceChildren(...groups);
    this.order = header.order;
    for (const key of [...this.cache.keys()]) if (!header.order.includes(key)) this.cache.delete(key);
  }

  group(index) {
    return this.layer.children[index] || null;
  }

  bbox(index) {
    const hit = this.cache.get(this.order[index]);
    return hit ? hit.entry.bbox : null;
  }

  error(index) {
    const hit = this.cache.get(this.order[index]);
    return hit ? hit.entry.error : null;
  }
}
