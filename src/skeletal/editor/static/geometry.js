// Editable paths: subpaths as {start, segments: [[kind, c1x, c1y, c2x, c2y, x, y]], closed}
// (kind 0 line, 1 cubic), written back as SVG path data; moving items.

const LINE = 0;

function n(v) {
  return String(Math.round(v * 1000) / 1000);
}

export function pathData(subpaths) {
  const out = [];
  for (const sp of subpaths) {
    out.push(`M ${n(sp.start[0])} ${n(sp.start[1])}`);
    for (const s of sp.segments) {
      out.push(s[0] === LINE ? `L ${n(s[5])} ${n(s[6])}`
        : `C ${n(s[1])} ${n(s[2])} ${n(s[3])} ${n(s[4])} ${n(s[5])} ${n(s[6])}`);
    }
    if (sp.closed) out.push("Z");
  }
  return out.join(" ");
}

export function clonePaths(subpaths) {
  return subpaths.map((sp) => ({ start: [...sp.start], closed: sp.closed,
    segments: sp.segments.map((s) => [...s]) }));
}

// Nodes of a path for editing: on-curve points and cubic handles, each with
// a setter that moves it (a node drags its neighbouring handles along).
export function editPoints(subpaths) {
  const points = [];
  subpaths.forEach((sp, si) => {
    const segs = sp.segments;
    points.push({ kind: "node", sub: si, at: -1, get: () => sp.start,
      move(dx, dy) {
        sp.start[0] += dx; sp.start[1] += dy;
        if (segs[0] && segs[0][0] !== LINE) { segs[0][1] += dx; segs[0][2] += dy; }
        if (sp.closed && segs.length) {
          const last = segs[segs.length - 1];
          last[5] += dx; last[6] += dy;
          if (last[0] !== LINE) { last[3] += dx; last[4] += dy; }
        }
        straighten(sp);
      } });
    segs.forEach((s, k) => {
      if (s[0] !== LINE) {
        points.push({ kind: "handle", sub: si, at: k, which: 1, get: () => [s[1], s[2]],
          anchor: () => (k === 0 ? sp.start : [segs[k - 1][5], segs[k - 1][6]]),
          move(dx, dy) { s[1] += dx; s[2] += dy; } });
        points.push({ kind: "handle", sub: si, at: k, which: 2, get: () => [s[3], s[4]],
          anchor: () => [s[5], s[6]],
          move(dx, dy) { s[3] += dx; s[4] += dy; } });
      }
      const closing = sp.closed && k === segs.length - 1;
      if (closing) return;
      points.push({ kind: "node", sub: si, at: k, get: () => [s[5], s[6]],
        move(dx, dy) {
          s[5] += dx; s[6] += dy;
          if (s[0] !== LINE) { s[3] += dx; s[4] += dy; }
          const next = segs[k + 1];
          if (next && next[0] !== LINE) { next[1] += dx; next[2] += dy; }
          straighten(sp);
        } });
    });
  });
  return points;
}

// Lines are stored as cubics with thirds as controls: keep them so.
function straighten(sp) {
  let prev = sp.start;
  for (const s of sp.segments) {
    if (s[0] === LINE) {
      s[1] = prev[0] + (s[5] - prev[0]) / 3; s[2] = prev[1] + (s[6] - prev[1]) / 3;
      s[3] = prev[0] + 2 * (s[5] - prev[0]) / 3; s[4] = prev[1] + 2 * (s[6] - prev[1]) / 3;
    }
    prev = [s[5], s[6]];
  }
}

export function translatePaths(subpaths, dx, dy) {
  const out = clonePaths(subpaths);
  for (const sp of out) {
    sp.start[0] += dx; sp.start[1] += dy;
    for (const s of sp.segments) for (let i = 1; i < 7; i += 2) { s[i] += dx; s[i + 1] += dy; }
  }
  return out;
}

function movePoints(points, dx, dy) {
  return points.map(([x, y]) => [Math.round((x + dx) * 1000) / 1000, Math.round((y + dy) * 1000) / 1000]);
}

// A copy of item JSON moved by (dx, dy); `paths` is its parsed path or null.
export function movedItem(item, paths, dx, dy) {
  const out = structuredClone(item);
  if (item.type === "application") {
    if (typeof item.path === "string" && paths) out.path = pathData(translatePaths(paths, dx, dy));
    else if (item.path && item.path.points) out.path.points = movePoints(item.path.points, dx, dy);
  } else if (item.type === "path" && paths) {
    out.d = pathData(translatePaths(paths, dx, dy));
  } else if (Array.isArray(item.points)) {
    out.points = movePoints(item.points, dx, dy);
  } else if (item.type === "image") {
    out.x = item.x + dx; out.y = item.y + dy;
  }
  return out;
}

// Start and end of an application's path, with the unit tangent at the start.
export function pathEnds(item, paths) {
  let pts = null;
  if (paths && paths.length) {
    const sp = paths[0];
    const segs = sp.segments;
    if (!segs.length) return null;
    const first = segs[0];
    const t0 = first[0] === LINE ? [first[5] - sp.start[0], first[6] - sp.start[1]]
      : [first[1] - sp.start[0], first[2] - sp.start[1]];
    const last = segs[segs.length - 1];
    pts = { start: sp.start, end: [last[5], last[6]], tangent: t0 };
  } else if (item.path && item.path.points && item.path.points.length > 1) {
    const p = item.path.points;
    pts = { start: p[0], end: p[p.length - 1], tangent: [p[1][0] - p[0][0], p[1][1] - p[0][1]] };
  }
  if (!pts) return null;
  const len = Math.hypot(pts.tangent[0], pts.tangent[1]) || 1;
  pts.tangent = [pts.tangent[0] / len, pts.tangent[1] / len];
  return pts;
}

// Distance from p to a path (cubics sampled 24 times each).
export function distanceToPath(subpaths, p) {
  let best = Infinity;
  for (const sp of subpaths) {
    let prev = sp.start;
    for (const s of sp.segments) {
      const p0 = prev, c1 = [s[1], s[2]], c2 = [s[3], s[4]], p3 = [s[5], s[6]];
      let a = p0;
      for (let k = 1; k <= 24; k++) {
        const t = k / 24, u = 1 - t;
        const b = [u * u * u * p0[0] + 3 * u * u * t * c1[0] + 3 * u * t * t * c2[0] + t * t * t * p3[0],
          u * u * u * p0[1] + 3 * u * u * t * c1[1] + 3 * u * t * t * c2[1] + t * t * t * p3[1]];
        best = Math.min(best, segmentDistance(p, a, b));
        a = b;
      }
      prev = p3;
    }
  }
  return best;
}

function segmentDistance(p, a, b) {
  const dx = b[0] - a[0], dy = b[1] - a[1];
  const len2 = dx * dx + dy * dy;
  const t = len2 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2)) : 0;
  return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}
