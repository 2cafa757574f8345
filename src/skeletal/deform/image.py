"""Sampled images as deformed triangle meshes (DESIGN §2.8).

An image shape is a rectangle of pixels. Bending is non-linear, so the image
is cut into a grid in the straight frame and every grid vertex is mapped by
the same ``mapping`` as the rest of the flesh; each triangle is then drawn
with the affine map of its texture coordinates. The grid is refined like
edges (DESIGN §2.4): its lines along the path start at the partition
boundaries (the arc lengths of the path's vertices), and a column or row of
cells is halved while any mapped cell's edge or diagonal midpoint lies
farther than ``tolerance`` (page units) from its mapped chord. Refinement
works on whole columns and rows, so the mesh stays conforming (no T-junctions,
no cracks).

The result, :class:`WarpedImage`, is the payload (``ShapeInfo.image``) of an
image shape whose single ring is the mesh's boundary: the deformed outline,
used for clipping and bounds.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from skeletal.deform.refine import partition_cuts
from skeletal.limits import BYTES_PER, charge
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.shapes import ImageShape
from skeletal.model.warped_image import WarpedImage

#: A column or row is halved at most this often (its cells are then 2⁻¹⁶ of the image).
MAX_DEPTH = 16
#: Refinement stops once the grid has this many cells (the error may then exceed the
#: tolerance; 65,536 cells is far past what any ordinary bend needs).
MAX_CELLS = 1 << 16
#: Samples along the image per line when locating partition crossings.
_CROSSING_SAMPLES = 65
#: Breakpoints closer than this (fraction of the image side) are merged.
_MERGE = 1e-9

#: A mesh: page vertices ``(n, 2)``, their texture parameters ``(n, 2)``, triangles
#: ``(m, 3)`` and the outline's vertex indices ``(k,)``.
_Mesh = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


# -- the grid --------------------------------------------------------------------


def _bilinear(corners: np.ndarray, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Rows at parameters ``(s, t)``; ``corners`` at (0,0), (1,0), (1,1), (0,1)."""
    s, t = s[:, None], t[:, None]
    rows: np.ndarray = ((1 - s) * (1 - t) * corners[0] + s * (1 - t) * corners[1]
                        + s * t * corners[2] + (1 - s) * t * corners[3])
    return rows


def _crossings(corners: np.ndarray, split_x: Callable[[np.ndarray], np.ndarray],
               partitions: np.ndarray, along: int) -> np.ndarray:
    """Parameters (along axis ``along``) where lines at the other parameter 0, ½, 1
    cross a partition boundary (linear interpolation between samples)."""
    if not len(partitions):
        return np.zeros(0)
    a = np.linspace(0.0, 1.0, _CROSSING_SAMPLES)
    out = []
    for b in (0.0, 0.5, 1.0):
        other = np.full_like(a, b)
        s, t = (a, other) if along == 0 else (other, a)
        x = split_x(_bilinear(corners, s, t))
        # a crossing at a sample counts
        seg, f = partition_cuts(x[:-1], x[1:], partitions, at_ends=True,
                                per=BYTES_PER["points"])
        out.append(a[seg] + f * (a[1] - a[0]))
    return np.concatenate(out)


def _breaks(values: np.ndarray) -> np.ndarray:
    v = np.unique(np.clip(np.concatenate([[0.0, 1.0], values]), 0.0, 1.0))
    keep = np.ones(len(v), bool)
    keep[1:] = np.diff(v) > _MERGE
    keep[-1] = True
    v = v[keep]
    if len(v) > 2 and v[-1] - v[-2] <= _MERGE:
        v = np.delete(v, -2)
    return v


def _dist(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    dist: np.ndarray = np.hypot(p[..., 0] - q[..., 0], p[..., 1] - q[..., 1])
    return dist


def grid_mesh(corners: np.ndarray, mapping: Callable[[np.ndarray], np.ndarray],
              split_x: Callable[[np.ndarray], np.ndarray], partitions: np.ndarray,
              tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A refined grid over a quadrilateral of the straight frame, mapped to the page.

    ``corners`` ``(4, k)``: straight-frame rows of the image's corners in ring
    order (texture (0,0), (1,0), (1,1), (0,1)); inside, rows are bilinear in
    the texture parameters ``(s, t)``, as edges are linear in :func:`refine`.
    The first cells are the columns between partition crossings; a cell is
    halved across ``s`` when an edge along ``s`` misses, across ``t`` when an
    edge along ``t`` misses, and across its longer side (on the page) when
    only its diagonal misses: a bend refines along the path, a joint only
    near itself.
    Returns page ``vertices`` ``(n, 2)``, parameters ``st`` ``(n, 2)`` in
    ``[0, 1]²``, ``triangles`` ``(m, 3)`` and the boundary ``outline`` in ring order.
    """
    corners = np.asarray(corners, dtype=np.float64)
    xc = split_x(corners)
    reach_s = abs((xc[1] - xc[0]) + (xc[2] - xc[3]))
    reach_t = abs((xc[3] - xc[0]) + (xc[2] - xc[1]))
    along = 0 if reach_s >= reach_t else 1
    axes = [np.array([0.0, 1.0]), np.array([0.0, 1.0])]
    axes[along] = _breaks(_crossings(corners, split_x, np.asarray(partitions), along))
    _charge_cells((len(axes[0]) - 1) * (len(axes[1]) - 1))
    a0, a1 = np.meshgrid(axes[0][:-1], axes[1][:-1], indexing="ij")
    b0, b1 = np.meshgrid(axes[0][1:], axes[1][1:], indexing="ij")
    cells = np.column_stack([a0.ravel(), b0.ravel(), a1.ravel(), b1.ravel()])  # s0 s1 t0 t1
    done = [np.zeros((0, 4))]
    count = len(cells)
    min_step = 2.0 ** -MAX_DEPTH
    for _ in range(MAX_DEPTH + 1):
        if not len(cells):
            break
        s0, s1, t0, t1 = cells.T
        sm, tm = 0.5 * (s0 + s1), 0.5 * (t0 + t1)
        # corners 00 10 11 01, then mids of bottom, right, top, left, then the centre
        ss = np.stack([s0, s1, s1, s0, sm, s1, sm, s0, sm], 1)
        tt = np.stack([t0, t0, t1, t1, t0, tm, t1, tm, tm], 1)
        P = mapping(_bilinear(corners, ss.ravel(), tt.ravel())).reshape(-1, 9, 2)
        chord = 0.5 * (P[:, [0, 1, 2, 3, 0]] + P[:, [1, 2, 3, 0, 2]])
        bad = _dist(P[:, 4:], chord) > tolerance  # bottom, right, top, left, diagonal
        cut_s, cut_t = bad[:, 0] | bad[:, 2], bad[:, 1] | bad[:, 3]
        # a diagonal that misses while the edges hold (the cell's twist): halve the
        # cell across its longer side on the page
        twist = bad[:, 4] & ~(cut_s | cut_t)
        along_s = _dist(P[:, 1], P[:, 0]) + _dist(P[:, 2], P[:, 3])
        along_t = _dist(P[:, 3], P[:, 0]) + _dist(P[:, 2], P[:, 1])
        cut_s = (cut_s | (twist & (along_s >= along_t))) & (s1 - s0 > min_step)
        cut_t = (cut_t | (twist & (along_s < along_t))) & (t1 - t0 > min_step)
        grown = count + int(cut_s.sum()) + int(cut_t.sum()) + int((cut_s & cut_t).sum())
        if grown > MAX_CELLS:
            break
        _charge_cells(grown - count)
        count = grown
        keep = ~(cut_s | cut_t)
        done.append(cells[keep])
        parts = []
        for cs, ct in ((True, False), (False, True), (True, True)):
            m = (cut_s == cs) & (cut_t == ct)
            c0, c1, d0, d1 = cells[m].T
            cm, dm = 0.5 * (c0 + c1), 0.5 * (d0 + d1)
            sp = [(c0, cm), (cm, c1)] if cs else [(c0, c1)]
            tp = [(d0, dm), (dm, d1)] if ct else [(d0, d1)]
            parts += [np.column_stack([a, b, c, d]) for a, b in sp for c, d in tp]
        cells = np.concatenate(parts)
    done.append(cells)
    return _triangulate(np.concatenate(done), corners, mapping)


def _charge_cells(cells: int) -> None:
    """Charge ``cells`` more grid cells (up to four triangles each) before they are made."""
    charge(4 * cells, "triangles", "tolerance", "the mesh of a bent image; use a larger "
           "tolerance")


def _ranges(order: np.ndarray, lo: np.ndarray, n: np.ndarray,
            reverse: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``order[lo:lo+n]`` for every row (reversed if asked), concatenated, and the row of each."""
    row = np.repeat(np.arange(len(lo)), n)
    j = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    pick = lo[row] + (n[row] - 1 - j if reverse else j)
    return order[pick], row, j


def _triangulate(cells: np.ndarray, corners: np.ndarray,
                 mapping: Callable[[np.ndarray], np.ndarray]) -> _Mesh:
    """Vertices, parameters, triangles and outline of leaf cells ``(c, 4)`` (s0 s1 t0 t1).

    A side that holds corners of smaller neighbouring cells keeps them (no
    T-junctions): such a cell becomes a fan around its centre; others two
    triangles.
    """
    s0, s1, t0, t1 = cells.T
    cs = np.stack([s0, s1, s1, s0], 1).ravel()
    ct = np.stack([t0, t0, t1, t1], 1).ravel()
    su, si = np.unique(cs, return_inverse=True)
    tu, ti = np.unique(ct, return_inverse=True)
    key = si * len(tu) + ti
    uniq, corner_id = np.unique(key, return_inverse=True)
    corner_id = corner_id.reshape(-1, 4)
    vs, vt = uniq // len(tu), uniq % len(tu)  # ranks of every vertex
    n_s, n_t = len(su), len(tu)
    by_row = np.argsort(vt * n_s + vs, kind="stable")  # same t, increasing s
    row_key = (vt * n_s + vs)[by_row]
    by_col = np.argsort(vs * n_t + vt, kind="stable")  # same s, increasing t
    col_key = (vs * n_t + vt)[by_col]
    r = si.reshape(-1, 4)
    q = ti.reshape(-1, 4)
    rs0, rs1, rt0, rt1 = r[:, 0], r[:, 1], q[:, 0], q[:, 2]

    def side(keys: np.ndarray, fixed: np.ndarray, a: np.ndarray, b: np.ndarray,
             width: int) -> tuple[np.ndarray, np.ndarray]:
        lo = np.searchsorted(keys, fixed * width + a, side="right")
        hi = np.searchsorted(keys, fixed * width + b, side="left")
        return lo, np.maximum(hi - lo, 0)

    sides = [side(row_key, rt0, rs0, rs1, n_s), side(col_key, rs1, rt0, rt1, n_t),
             side(row_key, rt1, rs0, rs1, n_s), side(col_key, rs0, rt0, rt1, n_t)]
    orders = [(by_row, False), (by_col, False), (by_row, True), (by_col, True)]
    lens = np.ones((len(cells), 8), np.int64)
    for k, (_, n) in enumerate(sides):
        lens[:, 2 * k + 1] = n
    offsets = np.cumsum(lens.ravel()) - lens.ravel()
    offsets = offsets.reshape(-1, 8)
    poly = np.empty(int(lens.sum()), np.int64)
    for k in range(4):
        poly[offsets[:, 2 * k]] = corner_id[:, k]
        (lo, n), (order, rev) = sides[k], orders[k]
        vals, row, j = _ranges(order, lo, n, rev)
        poly[offsets[row, 2 * k + 1] + j] = vals
    size = lens.sum(axis=1)
    start = offsets[:, 0]
    # triangles: plain cells split along the 00-11 diagonal, others fanned around their centre
    plain = size == 4
    p = start[plain]
    tris = [np.stack([poly[p], poly[p + 1], poly[p + 2]], 1),
            np.stack([poly[p], poly[p + 2], poly[p + 3]], 1)]
    fan = np.flatnonzero(~plain)
    n_vert = len(uniq)
    centre = n_vert + np.arange(len(fan))
    m = size[fan]
    row = np.repeat(np.arange(len(fan)), m)
    j = np.arange(int(m.sum())) - np.repeat(np.cumsum(m) - m, m)
    a = poly[start[fan][row] + j]
    b = poly[start[fan][row] + (j + 1) % m[row]]
    tris.append(np.stack([centre[row], a, b], 1))
    st = np.concatenate([np.column_stack([su[vs], tu[vt]]),
                         np.column_stack([0.5 * (s0 + s1)[fan], 0.5 * (t0 + t1)[fan]])])
    # outline: bottom (t = 0) left to right, right side down, top right to left, left side up
    last_s, last_t = n_s - 1, n_t - 1
    rank = [(vt == 0) & (vs < last_s), (vs == last_s) & (vt < last_t),
            (vt == last_t) & (vs > 0), (vs == 0) & (vt > 0)]
    keys = [vs, vt, -vs, -vt]
    outline = np.concatenate([np.flatnonzero(mk)[np.argsort(kk[mk], kind="stable")]
                              for mk, kk in zip(rank, keys, strict=True)])
    P = mapping(_bilinear(corners, st[:, 0], st[:, 1]))
    return P, st, np.concatenate(tris), outline


# -- an already warped image bent again (higher-order strokes) ---------------------


def subdivided_mesh(rows: np.ndarray, uv: np.ndarray, triangles: np.ndarray,
                    outline: np.ndarray, mapping: Callable[[np.ndarray], np.ndarray],
                    tolerance: float) -> _Mesh:
    """A triangle mesh (straight-frame ``rows``) mapped to the page and refined.

    Every edge whose mapped midpoint lies farther than ``tolerance`` from its
    mapped chord is halved, in every triangle that has it (a triangle with
    one, two or three halved edges becomes two, three or four), so the mesh
    stays conforming; repeated until no edge misses. Returns ``vertices``,
    ``uv``, ``triangles`` and ``outline``.
    """
    rows, uv = np.asarray(rows, np.float64), np.asarray(uv, np.float64)
    tri, outline = np.asarray(triangles, np.int64), np.asarray(outline, np.int64)
    for _ in range(MAX_DEPTH):
        n = len(rows)
        P = mapping(rows)
        pairs = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
        edges, inverse = np.unique(pairs, axis=0, return_inverse=True)
        eid = inverse.reshape(3, -1).T  # (m, 3): edges 01, 12, 20 of every triangle
        mid_rows = 0.5 * (rows[edges[:, 0]] + rows[edges[:, 1]])
        bad = _dist(mapping(mid_rows), 0.5 * (P[edges[:, 0]] + P[edges[:, 1]])) > tolerance
        if not bad.any():
            return P, uv, tri, outline
        flags = bad[eid]
        count = flags.sum(axis=1)
        if len(tri) + int(count.sum()) > 2 * MAX_CELLS:
            return P, uv, tri, outline
        new_id = np.full(len(edges), -1, np.int64)
        new_id[bad] = n + np.arange(int(bad.sum()))
        # rotate each triangle: one halved edge first (01), or the kept edge last (20)
        first = np.argmax(flags, axis=1)
        kept = np.argmin(flags, axis=1)
        turn = np.where(count == 1, first, np.where(count == 2, (kept + 1) % 3, 0))
        order = (np.arange(3)[None, :] + turn[:, None]) % 3
        v = np.take_along_axis(tri, order, axis=1)
        m = np.take_along_axis(new_id[eid], order, axis=1)  # mids of 01, 12, 20
        a, b, c = v.T
        m01, m12, m20 = m.T
        out = [tri[count == 0]]
        one, two, three = count == 1, count == 2, count == 3
        out += [np.stack(x, 1) for x in ((a[one], m01[one], c[one]), (m01[one], b[one], c[one]))]
        out += [np.stack(x, 1) for x in ((m01[two], b[two], m12[two]),
                                         (a[two], m01[two], m12[two]), (a[two], m12[two], c[two]))]
        out += [np.stack(x, 1) for x in ((a[three], m01[three], m20[three]),
                                         (m01[three], b[three], m12[three]),
                                         (m20[three], m12[three], c[three]),
                                         (m01[three], m12[three], m20[three]))]
        tri = np.concatenate(out)
        rows = np.concatenate([rows, mid_rows[bad]])
        uv = np.concatenate([uv, 0.5 * (uv[edges[bad, 0]] + uv[edges[bad, 1]])])
        # halved outline edges gain their midpoints
        nxt = np.roll(outline, -1)
        key = np.minimum(outline, nxt) * n + np.maximum(outline, nxt)
        at = np.searchsorted(edges[:, 0] * n + edges[:, 1], key)
        mids = new_id[at]
        ring = np.stack([outline, mids], 1).ravel()
        outline = ring[ring >= 0]
    return mapping(rows), uv, tri, outline


# -- the hook for apply ------------------------------------------------------------


def warp_images(flesh: Picture, rows: np.ndarray, coords: np.ndarray, offsets: np.ndarray,
                shapes: tuple[ShapeInfo, ...], mapping: Callable[[np.ndarray], np.ndarray],
                split_x: Callable[[np.ndarray], np.ndarray], partitions: np.ndarray,
                tolerance: float,
                frame: Callable[[np.ndarray, np.ndarray, int], np.ndarray] | None = None
                ) -> tuple[np.ndarray, np.ndarray, tuple[ShapeInfo, ...]]:
    """Replace the refined rings of ``flesh``'s image shapes by warped meshes.

    ``rows`` are the straight-frame rows of ``flesh.coords``; ``coords`` and
    ``offsets`` the refined page rings of every flesh ring; ``shapes`` the
    output shape infos. An image shape's ring becomes its mesh's outline and
    its payload a :class:`WarpedImage`. A payload that is already a
    ``WarpedImage`` (an application's result used as flesh) is bent again,
    its vertices taken to the straight frame by ``frame(xy, anchor_ids, shape)``.
    Returns new ``coords``, ``offsets`` and ``shapes``; drawing order is kept.
    """
    images = [s for s, info in enumerate(shapes) if info.kind == "image"]
    if not images:
        return coords, offsets, shapes
    rings = [coords[offsets[r]:offsets[r + 1]] for r in range(len(offsets) - 1)]
    out = list(shapes)
    for s in images:
        info = out[s]
        r0, r1 = int(flesh.shape_offsets[s]), int(flesh.shape_offsets[s + 1])
        if r1 - r0 != 1:
            continue
        lo, hi = int(flesh.ring_offsets[r0]), int(flesh.ring_offsets[r0 + 1])
        image = info.image
        if isinstance(image, ImageShape) and hi - lo == 4:
            P, st, tri, outline = grid_mesh(rows[lo:hi], mapping, split_x, partitions, tolerance)
            h, w = image.pixels.shape[:2]
            warped = WarpedImage(image.pixels, P, st * [w, h], tri, outline, image)
        elif isinstance(image, WarpedImage) and frame is not None:
            image = image.fitted(flesh.coords[lo:hi])
            ids = np.full(len(image.vertices), flesh.vertex_anchors[lo] if hi > lo else -1,
                          np.int32)
            P, uv, tri, outline = subdivided_mesh(frame(image.vertices, ids, s), image.uv,
                                                  image.triangles, image.outline, mapping,
                                                  tolerance)
            warped = WarpedImage(image.pixels, P, uv, tri, outline, image.source)
        else:
            continue
        rings[r0] = warped.vertices[warped.outline]
        out[s] = ShapeInfo(info.kind, info.style, info.radius, warped, info.hide_backface)
    sizes = [len(r) for r in rings]
    new_coords = np.concatenate(rings) if rings else np.zeros((0, 2))
    return new_coords, np.concatenate([[0], np.cumsum(sizes)]), tuple(out)
