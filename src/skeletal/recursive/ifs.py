"""``ifs``: random iteration of a recursive stroke (paper, Higher Order Stroke Definition).

Each self-application is a map of the stroke's parametric coordinates
(``x = u·(q−B0)/b``, ``y = v·(q−B0)/t``) to themselves: to definition
coordinates, through the application's deformation (a point set, no
refinement), and back. A point is repeatedly mapped through a randomly
chosen map, picked with probability proportional to its coverage (the area
of the image of the unit square). Many chains run at once; each step groups
the points by their chosen map, so there is no per-point Python loop.
Applications that are exactly affine use their matrix.

Settings read from ``stroke.recursion`` (``"mode": "ifs"``):

- ``points`` — dots drawn (default 50,000, at most 10,000,000);
- ``seed`` — seed of ``numpy.random.default_rng`` (default 0);
- ``burn_in`` — steps of every chain discarded before points are kept
  (default 64, at most 10,000); chains start at uniformly random points of
  the unit square;
- ``radius`` — dot radius in definition units (default 0.0015 × the backbone
  length: a 50,000-point fern reads as a solid frond, not as blobs, at a
  width about its backbone length);
- ``fill`` — dot colour (default ``"black"``).

The non-recursive flesh (if any) is drawn once, unmapped, above the dots;
``expand`` repeats it at every level. A system whose points leave
``|p| ≤ 1e6`` (parametric units) or become non-finite, or an affine system
that expands area on average (``Σ pᵢ·log|det Aᵢ| ≥ 0``, so it cannot
contract), raises :class:`~skeletal.errors.RecursionLimitError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skeletal.deform.apply import condensation_picture
from skeletal.deform.evaluation import Evaluation, evaluation_or_new
from skeletal.deform.higher import self_applications
from skeletal.deform.mapping import affine_matrix, point_map
from skeletal.errors import GeometryError, InputError, RecursionLimitError
from skeletal.limits import charge
from skeletal.model.application import Application
from skeletal.model.picture import Picture, ShapeInfo
from skeletal.model.shapes import ApplicationShape
from skeletal.model.stroke import Stroke
from skeletal.model.style import Style

DEFAULT_POINTS = 50_000
DEFAULT_SEED = 0
DEFAULT_BURN_IN = 64
MAX_POINTS = 10_000_000
MAX_BURN_IN = 10_000
#: Default dot radius as a fraction of the backbone length.
RADIUS_FRACTION = 0.0015
#: Chains iterated at once (fewer if fewer points are asked for).
CHAINS = 65_536
#: Parametric distance from the origin past which a point has escaped.
ESCAPE = 1e6
#: Work charged per map (points): preparing its bent path and running it every step of
#: the game cost some 10–20 ms each, so 500 maps are refused by the default budget.
POINTS_PER_MAP = 32_768
#: Curved self-applications are flattened to this fraction of the backbone length.
MAP_TOLERANCE = 1e-4
#: Samples per side of the unit square when measuring a non-affine map's coverage.
BOUNDARY_SAMPLES = 1024
#: Steps between escape checks.
_CHECK_EVERY = 4


@dataclass(frozen=True, eq=False)
class ParametricMap:
    """One self-application as a map of parametric coordinates ``(n, 2) → (n, 2)``;
    ``matrix`` is its 2x3 matrix when it is exactly affine, else ``None``."""

    function: Callable[[np.ndarray], np.ndarray]
    matrix: np.ndarray | None = None

    def __call__(self, p: np.ndarray) -> np.ndarray:
        return self.function(p)


def frame_matrices(stroke: Stroke) -> tuple[np.ndarray, np.ndarray]:
    """2x3 matrices from parametric to definition coordinates and back."""
    u, v = stroke.axes
    lin = np.column_stack([stroke.backbone_length * u, stroke.thickness * v])
    to_def = np.column_stack([lin, stroke.backbone[0]])
    inv = np.linalg.inv(lin)
    return to_def, np.column_stack([inv, -inv @ stroke.backbone[0]])


def _compose(outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
    return np.column_stack([outer[:, :2] @ inner[:, :2], outer[:, :2] @ inner[:, 2] + outer[:, 2]])


def _affine(m: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    lin, off = m[:, :2].copy(), m[:, 2].copy()
    return lambda p: np.asarray(p, dtype=np.float64).reshape(-1, 2) @ lin.T + off


def parametric_map(app: Application) -> ParametricMap:
    """``app`` (a self-application of ``app.stroke``) on parametric coordinates."""
    to_def, to_par = frame_matrices(app.stroke)
    m = affine_matrix(app)
    if m is not None:
        mp = _compose(to_par, _compose(m, to_def))
        return ParametricMap(_affine(mp), mp)
    fwd, back, inner = _affine(to_def), _affine(to_par), point_map(app)
    return ParametricMap(lambda p: back(inner(fwd(p))))


def parametric_maps(stroke: Stroke) -> list[ParametricMap]:
    """The stroke's self-applications as parametric maps, in flesh order; each charged
    :data:`POINTS_PER_MAP` points before any is prepared."""
    count = sum(isinstance(s, ApplicationShape) for s in stroke.shapes)
    charge(count * POINTS_PER_MAP, "points", "flesh",
           f"{count:,} self-applications as chaos-game maps")
    tol = MAP_TOLERANCE * stroke.backbone_length
    return [parametric_map(a) for a in self_applications(stroke, tol)]


def unit_square_boundary(n: int = BOUNDARY_SAMPLES) -> np.ndarray:
    """``4n`` points around ``[0,1]×[0,1]`` (counter-clockwise in parametric terms)."""
    t = np.arange(n) / n
    z, o = np.zeros(n), np.ones(n)
    return np.concatenate([np.column_stack(c) for c in
                           ((t, z), (o, t), (1 - t, o), (z, 1 - t))])


def coverage(maps: list[ParametricMap]) -> np.ndarray:
    """``|area|`` of the image of the parametric unit square under every map: ``|det|``
    for affine maps, else the shoelace area of its densely sampled mapped boundary."""
    out = np.empty(len(maps))
    ring = unit_square_boundary()
    for i, m in enumerate(maps):
        if m.matrix is not None:
            out[i] = abs(np.linalg.det(m.matrix[:, :2]))
            continue
        q = m(ring)
        x, y = q[:, 0], q[:, 1]
        out[i] = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))
    return out


def weights(maps: list[ParametricMap]) -> np.ndarray:
    """Probabilities of the maps: their coverage, normalised (checked to be usable)."""
    c = coverage(maps)
    total = float(c.sum())
    if not (np.all(np.isfinite(c)) and total > 0):
        raise RecursionLimitError("the self-applications cover no area (every map is "
                                  "degenerate); the random iteration has nothing to draw",
                                  "recursion")
    p = c / total
    if all(m.matrix is not None for m in maps):
        live = p > 0
        rate = float(np.sum(p[live] * np.log(c[live])))
        if rate >= 0:
            raise RecursionLimitError(
                "the self-applications are not contractive: on average they do not shrink "
                f"area (Σ p·log|det| = {rate:.3g} ≥ 0), so the random iteration diverges; "
                "make the applications shorter or narrower than the stroke", "recursion")
    return p


def chaos_game(maps: list[ParametricMap], probabilities: np.ndarray, points: int, *,
               seed: int | np.random.Generator = 0, burn_in: int = DEFAULT_BURN_IN,
               chains: int = CHAINS) -> np.ndarray:
    """``points`` samples ``(points, 2)`` of the IFS's invariant measure (parametric).

    ``min(points, chains)`` chains start at random points of the unit square,
    run ``burn_in`` discarded steps and then record every step until
    ``points`` points are kept (chain-major within a step). Escaping or
    non-finite points raise ``RecursionLimitError``.
    """
    if not 1 <= points <= MAX_POINTS:
        raise RecursionLimitError(f"points must be between 1 and {MAX_POINTS:,}, got {points}",
                                  "recursion/points")
    if not 0 <= burn_in <= MAX_BURN_IN:
        raise RecursionLimitError(f"burn_in must be between 0 and {MAX_BURN_IN:,}, "
                                  f"got {burn_in}", "recursion/burn_in")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    n = max(1, min(points, chains))
    cum = np.cumsum(np.asarray(probabilities, dtype=np.float64))
    cum /= cum[-1]
    affine = all(f.matrix is not None for f in maps)
    if affine:
        A = np.stack([f.matrix for f in maps if f.matrix is not None])  # all of them
        a, c, e, b, d, f_ = (np.ascontiguousarray(A[:, i, j])
                             for i, j in ((0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)))
    xy = rng.random((n, 2))
    x, y = xy[:, 0].copy(), xy[:, 1].copy()
    steps = burn_in + -(-points // n)
    out = np.empty((points, 2))
    kept = 0
    with np.errstate(all="ignore"):
        for step in range(steps):
            k = _choose(cum, rng.random(n))
            if affine:
                x, y = a[k] * x + c[k] * y + e[k], b[k] * x + d[k] * y + f_[k]
            else:
                x, y = _grouped_step(maps, k, x, y)
            record = step >= burn_in
            if record or step % _CHECK_EVERY == _CHECK_EVERY - 1:
                _check_escape(x, y, step)
            if record:
                take = min(n, points - kept)
                out[kept:kept + take, 0] = x[:take]
                out[kept:kept + take, 1] = y[:take]
                kept += take
    return out


def _choose(cum: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Map index of every uniform ``r``: the number of cumulative weights ``≤ r``."""
    m = len(cum)
    if m > 8:
        return np.minimum(np.searchsorted(cum, r, side="right"), m - 1)
    k = np.zeros(len(r), np.intp)
    for c in cum[:-1]:
        k += r >= c
    return k


def _grouped_step(maps, k, x, y):
    order = np.argsort(k, kind="stable")
    bounds = np.searchsorted(k[order], np.arange(len(maps) + 1))
    nx, ny = np.empty_like(x), np.empty_like(y)
    for i, fn in enumerate(maps):
        idx = order[bounds[i]:bounds[i + 1]]
        if not len(idx):
            continue
        q = fn(np.column_stack([x[idx], y[idx]]))
        nx[idx], ny[idx] = q[:, 0], q[:, 1]
    return nx, ny


def _check_escape(x: np.ndarray, y: np.ndarray, step: int) -> None:
    reach = max(float(np.abs(x).max()), float(np.abs(y).max()))
    if not reach <= ESCAPE:
        what = "became non-finite" if not math.isfinite(reach) else "escaped past 1e6"
        raise RecursionLimitError(
            f"the random iteration diverges: points {what} (parametric units) after "
            f"{step + 1} steps; the self-applications are not contractive on average — "
            "make them shorter or narrower than the stroke", "recursion")


def settings(stroke: Stroke) -> dict:
    """The ``ifs`` settings of ``stroke`` with the defaults filled in."""
    r = dict(stroke.recursion or {})
    out = {
        "points": int(r.get("points", DEFAULT_POINTS)),
        "seed": int(r.get("seed", DEFAULT_SEED)),
        "burn_in": int(r.get("burn_in", DEFAULT_BURN_IN)),
        "radius": float(r.get("radius", RADIUS_FRACTION * stroke.backbone_length)),
        "fill": r.get("fill", "black"),
    }
    if not (math.isfinite(out["radius"]) and out["radius"] > 0):
        raise InputError(f"radius must be a positive number, got {r.get('radius')!r}",
                         "recursion/radius")
    return out


def ifs_points(stroke: Stroke, evaluation: Evaluation | None = None) -> np.ndarray:
    """The attractor's sample points in definition coordinates (memoised per stroke in
    ``evaluation``'s cache)."""
    return evaluation_or_new(evaluation).cache.get("ifs_points", stroke,
                                                   lambda: _ifs_points(stroke))


def _ifs_points(stroke: Stroke) -> np.ndarray:
    cfg = settings(stroke)
    maps = parametric_maps(stroke)
    # the points, and their mapping and bending by every item that draws them, up front
    charge(3 * cfg["points"], "points", "recursion/points",
           f"{cfg['points']:,} chaos-game points")
    charge(cfg["points"] + cfg["burn_in"] * min(cfg["points"], CHAINS), "iterations",
           "recursion/points", f"{cfg['points']:,} chaos-game points")
    par = chaos_game(maps, weights(maps), cfg["points"], seed=cfg["seed"],
                     burn_in=cfg["burn_in"])
    to_def, _ = frame_matrices(stroke)
    pts = par @ to_def[:, :2].T + to_def[:, 2]
    pts.setflags(write=False)
    return pts


def ifs_picture(stroke: Stroke, tolerance: float, evaluation: Evaluation | None = None) -> Picture:
    """The stroke's flesh by random iteration: one ``points`` shape (definition
    coordinates), then the non-recursive flesh within ``tolerance`` definition units."""
    cfg = settings(stroke)
    dots = Picture.build([(ShapeInfo("points", Style(fill=cfg["fill"]), cfg["radius"]),
                           [(ifs_points(stroke, evaluation), False)])])
    return Picture.concat([dots, condensation_picture(stroke, tolerance, evaluation)])


def straight_application(backbone, thickness: float, matrix) -> dict:
    """The straight self-application whose map of parametric coordinates is ``matrix``.

    ``matrix`` is 2x3 ``[[a, c, e], [b, d, f]]``: ``(x, y) ↦ (a·x + c·y + e,
    b·x + d·y + f)`` for a stroke with this ``backbone`` ``[[x0, y0], [x1, y1]]``
    and ``thickness``. Returns ``{"path": [P0, P1], "width": w, "shear": deg}``
    (definition units): the path is the image of the backbone, and with
    ``T``, ``N = rot(T)`` its frame and ``v`` the stroke's lateral axis, the
    image of ``t·v`` is ``w·(sin φ·T + cos φ·N)`` — a negative width (twist)
    when the map reverses orientation. Needs a non-zero determinant.
    """
    bb = np.asarray(backbone, dtype=np.float64).reshape(2, 2)
    b = float(np.hypot(*(bb[1] - bb[0])))
    if not (b > 0 and thickness > 0):
        raise GeometryError("expected a backbone of non-zero length and a positive thickness",
                            "backbone")
    mp = np.asarray(matrix, dtype=np.float64).reshape(2, 3)
    u = (bb[1] - bb[0]) / b
    v = np.array([-u[1], u[0]])
    lin = np.column_stack([b * u, thickness * v])
    to_def = np.column_stack([lin, bb[0]])
    inv = np.linalg.inv(lin)
    to_par = np.column_stack([inv, -inv @ bb[0]])
    md = _compose(to_def, _compose(mp, to_par))
    L = md[:, :2]
    p0 = L @ bb[0] + md[:, 2]
    p1 = L @ bb[1] + md[:, 2]
    s = float(np.hypot(*(p1 - p0)))
    det = float(np.linalg.det(mp[:, :2]))
    if not (s > 0 and math.isfinite(det) and abs(det) > 1e-15):
        raise GeometryError(f"an affine map with determinant {det:g} is no application "
                            "(it must not collapse the plane)", "matrix")
    T = (p1 - p0) / s
    N = np.array([-T[1], T[0]])
    lv = L @ v * thickness
    c1, c2 = float(T @ lv), float(N @ lv)
    w = math.copysign(math.hypot(c1, c2), c2)
    return {"path": [p0.tolist(), p1.tolist()], "width": w,
            "shear": math.degrees(math.atan(c1 / c2))}
