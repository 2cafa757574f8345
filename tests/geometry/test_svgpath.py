"""SVG path parsing, checked against svgelements' independent parser."""

import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from svgelements import Arc, Close, CubicBezier, Line, Move, Path, QuadraticBezier

from skeletal.errors import PathDataError
from skeletal.geometry.bezier import cubic_points
from skeletal.geometry.path import CUBIC, LINE
from skeletal.geometry.svgpath import (
    ARC_RELATIVE_ERROR,
    arc_error,
    arc_piece_counts,
    parse_path,
)

REAL_WORLD = [
    # SVG 1.1 specification examples
    "M100,200 C100,100 250,100 250,200 S400,300 400,200",
    "M200,300 Q400,50 600,300 T1000,300",
    "M300,200 h-150 a150,150 0 1,0 150,-150 z",
    "M275,175 v-150 a150,150 0 0,0 -150,150 z",
    "M600,350 l 50,-25 a25,25 -30 0,1 50,-25 l 50,-25 a25,50 -30 0,1 50,-25 "
    "l 50,-25 a25,75 -30 0,1 50,-25 l 50,-25 a25,100 -30 0,1 50,-25 l 50,-25",
    "M 100 100 L 300 100 L 200 300 z",
    # icon sets: compact relative commands, arcs with packed flags
    "M12 2C6.48 2 2 6.48 2 12s4.48 10 10 10 10-4.48 10-10S17.52 2 12 2zm0 18c-4.41 0-8-3.59"
    "-8-8s3.59-8 8-8 8 3.59 8 8-3.59 8-8 8z",
    "M8 15A7 7 0 1 1 8 1a7 7 0 0 1 0 14m0 1A8 8 0 1 0 8 0a8 8 0 0 0 0 16",
    "M10 10a5 5 0 10 10 0a5 5 0 01-10 0z",
    "M19 6.41L17.59 5 12 10.59 6.41 5 5 6.41 10.59 12 5 17.59 6.41 19 12 13.41 17.59 19 19 "
    "17.59 13.41 12z",
    "M3 17.25V21h3.75L17.81 9.94l-3.75-3.75L3 17.25zM20.71 7.04c.39-.39.39-1.02 0-1.41l-2.34"
    "-2.34c-.39-.39-1.02-.39-1.41 0l-1.83 1.83 3.75 3.75 1.83-1.83z",
    "M256 8C119 8 8 119 8 256s111 248 248 248 248-111 248-248S393 8 256 8zm0 448c-110.5 0-200"
    "-89.5-200-200S145.5 56 256 56s200 89.5 200 200-89.5 200-200 200z",
    "M.5-.5l.5.5-1e-1,2E+1h-3.5v.25q1 1 2 0t2 0 2 0T9 9",
    # Inkscape style: absolute, commas, rotated ellipse arcs, large and small
    "m 10.5,20.25 c 5,-10 15,-10 20,0 s 15,10 20,0 q 10,-20 20,0 t 20,0 "
    "a 30,10 45 1 1 -40,10 A 5,15 -20 0 0 10.5,20.25 Z",
    "M0 0 A 1 1 0 0 1 10 0 a 2 1 30 1 0 -5 5 A 0 5 0 0 1 20 20 A 3 3 0 0 1 20 20 L 30 30",
    "M 0 0 Z l 5 5 Q 10 0 15 5 T 25 5 c 1 1 2 2 3 0 s 1 -1 2 0 z M 40 40 m 1 1 2 2 3 0",
]


def _our_segments(d):
    """Our segments as ``(kind, p0, c1, c2, p3)`` in drawing order across subpaths."""
    segs = []
    for sp in parse_path(d):
        for kind, cub in zip(sp.kinds, sp.cubics(), strict=True):
            segs.append((int(kind), cub))
    return segs


def _compare(d):
    ours = _our_segments(d)
    scale = max(1.0, max((float(np.abs(c).max()) for _, c in ours), default=1.0))
    atol = 1e-9 * scale
    t = np.linspace(0.0, 1.0, 9)
    i = 0
    for seg in Path(d):
        if isinstance(seg, Move):
            continue
        start, end = np.array(seg.start, float), np.array(seg.end, float)
        if isinstance(seg, Close) or isinstance(seg, Line):
            if isinstance(seg, Close) and np.array_equal(start, end):
                continue
            kind, cub = ours[i]
            assert kind == LINE
            np.testing.assert_allclose(cub[[0, 3]], [start, end], atol=atol)
            np.testing.assert_allclose(cub[1:3], [start + (end - start) / 3,
                                                  start + 2 * (end - start) / 3], atol=atol)
            i += 1
        elif isinstance(seg, CubicBezier | QuadraticBezier):
            kind, cub = ours[i]
            assert kind == CUBIC
            np.testing.assert_allclose(cubic_points(cub[None], t[None])[0], seg.npoint(t),
                                       atol=atol)
            i += 1
        elif isinstance(seg, Arc):
            if seg.sweep == 0:
                if np.array_equal(start, end):
                    continue  # omitted
                kind, cub = ours[i]
                assert kind == LINE
                np.testing.assert_allclose(cub[[0, 3]], [start, end], atol=atol)
                i += 1
                continue
            j = i
            while not np.allclose(ours[j][1][3], end, atol=atol, rtol=0):
                j += 1
            pieces = np.array([c for _, c in ours[i:j + 1]])
            assert all(k == CUBIC for k, _ in ours[i:j + 1])
            _check_arc(seg, pieces)
            i = j + 1
        else:
            raise AssertionError(f"unexpected segment {seg!r}")
    assert i == len(ours)


def _check_arc(seg, pieces):
    n = len(pieces)
    # piece ends and midpoints (exact on the ellipse by symmetry) at equal parameter steps
    ours = np.concatenate([cubic_points(pieces, np.full(n, 0.0)),
                           cubic_points(pieces, np.full(n, 0.5)), pieces[-1:, 3]])
    pos = np.concatenate([np.arange(n) / n, (np.arange(n) + 0.5) / n, [1.0]])
    radius = max(seg.rx, seg.ry)
    np.testing.assert_allclose(ours, seg.npoint(pos), atol=1e-6 * max(1.0, radius))
    # on svgelements' ellipse everywhere along the pieces (its centre is itself computed
    # to about 1e-7; the 1e-9 bound is checked against constructed ellipses below)
    t = np.linspace(0, 1, 101)
    q = cubic_points(pieces, np.broadcast_to(t, (n, len(t)))).reshape(-1, 2)
    rot = float(seg.get_rotation())
    c, s = np.cos(rot), np.sin(rot)
    rel = q - np.array(seg.center, float)
    x = (c * rel[:, 0] + s * rel[:, 1]) / seg.rx
    y = (-s * rel[:, 0] + c * rel[:, 1]) / seg.ry
    rho = np.hypot(x, y)
    assert np.max(np.abs(rho - 1.0)) * radius <= 1e-6 * max(1.0, radius)
    # and the pieces sweep the same way and as far as svgelements' arc
    ang = np.unwrap(np.arctan2(y, x))
    assert ang[-1] - ang[0] == pytest.approx(float(seg.sweep), abs=1e-6)
    assert np.all(np.diff(ang) * np.sign(seg.sweep) > -1e-12)


@pytest.mark.parametrize("d", REAL_WORLD)
def test_matches_svgelements(d):
    _compare(d)


_NUM = st.floats(-200, 200, allow_nan=False).map(lambda v: round(v, 3))
_RAD = st.floats(0.5, 80).map(lambda v: round(v, 2))
_FLAG = st.sampled_from(["0", "1"])


def _fmt(v):
    text = repr(v)
    return text[:-2] if text.endswith(".0") else text


@st.composite
def _path_data(draw):
    sep = draw(st.sampled_from([" ", ",", "  ", "\n"]))
    parts = [f"M{_fmt(draw(_NUM))}{sep}{_fmt(draw(_NUM))}"]
    prev = "M"
    for _ in range(draw(st.integers(1, 8))):
        cmd = draw(st.sampled_from(list("LlHhVvCcSsQqTtAaZz")))
        if (cmd in "Ss" and prev in "QqTt") or (cmd in "Tt" and prev in "CcSs"):
            parts.append("l1 1")  # svgelements reflects across curve types, SVG does not
        prev = cmd
        arity = {"L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
        groups = []
        for _ in range(0 if cmd in "Zz" else draw(st.integers(1, 3))):
            if cmd in "Aa":
                vals = [_fmt(draw(_RAD)), _fmt(draw(_RAD)), _fmt(draw(_NUM)), draw(_FLAG),
                        draw(_FLAG), _fmt(draw(_NUM)), _fmt(draw(_NUM))]
            else:
                vals = [_fmt(draw(_NUM)) for _ in range(arity[cmd.upper()])]
            groups.append(sep.join(vals))
        parts.append(cmd + " " + sep.join(groups))
    return " ".join(parts)


@settings(max_examples=60, deadline=None)
@given(_path_data())
def test_random_paths_match_svgelements(d):
    _compare(d)


def _nodes(d):
    return [sp.nodes().tolist() for sp in parse_path(d)]


def test_compact_numbers():
    assert _nodes("M.5-.5l.5.5-1e-1,2E+1h-3.5v.25") == [
        [[0.5, -0.5], [1.0, 0.0], [0.9, 20.0], [-2.6, 20.0], [-2.6, 20.25]]]
    assert _nodes("M1.5.5.25.25") == [[[1.5, 0.5], [0.25, 0.25]]]
    assert _nodes("M1e2-1E-1 1.e1 0") == [[[100.0, -0.1], [10.0, 0.0]]]


def test_packed_arc_flags():
    a = parse_path("M0 0a1 1 0 0010 0")[0]
    b = parse_path("M0 0 a 1 1 0 0 0 10 0")[0]
    np.testing.assert_array_equal(a.ctrl, b.ctrl)
    c = parse_path("M0 0a1 1 0 1,110,0")[0]
    np.testing.assert_array_equal(c.ctrl[-1, 2], [10, 0])


def test_subpaths_and_closepath():
    sps = parse_path("M0 0 L10 0 L10 10 Z L 5 5 m 1 1 z M 7 7 M 8 8 9 9")
    assert [sp.closed for sp in sps] == [True, False, True, False, False]
    assert sps[0].segment_count == 3 and np.array_equal(sps[0].ctrl[-1, 2], [0, 0])
    np.testing.assert_array_equal(sps[1].start, [0, 0])  # after Z the point is the start
    np.testing.assert_array_equal(sps[2].start, [6, 6])  # m relative to the previous end (5,5)
    assert sps[2].segment_count == 0
    assert sps[3].segment_count == 0  # a lone moveto is kept
    assert sps[4].segment_count == 1 and sps[4].kinds[0] == LINE  # extra pairs: lineto


def test_closepath_adds_line_only_when_needed():
    (sp,) = parse_path("M0 0 L10 0 L0 0 Z")
    assert sp.segment_count == 2 and sp.closed
    (sp,) = parse_path("M0 0 L10 0 L10 10 z")
    assert sp.segment_count == 3 and np.array_equal(sp.ctrl[-1, 2], sp.start)
    (sp,) = parse_path("M3 4 Z Z")
    assert sp.segment_count == 0 and sp.closed


def test_reflection_rules():
    # S after a non-curve: first control point is the current point
    (sp,) = parse_path("M0 0 L1 0 S 3 1 4 0")
    np.testing.assert_allclose(sp.ctrl[1, 0], [1, 0])
    # S after C reflects the second control point
    (sp,) = parse_path("M0 0 C 0 1 2 1 2 0 S 4 -1 4 0")
    np.testing.assert_allclose(sp.ctrl[1, 0], [2, -1])
    # T after Q reflects the quadratic control point; after a line it is the current point
    (sp,) = parse_path("M0 0 Q 1 1 2 0 T 4 0")
    q = np.array([3.0, -1.0])
    np.testing.assert_allclose(sp.ctrl[1, 0], [2, 0] + 2 / 3 * (q - [2, 0]))
    (sp,) = parse_path("M0 0 L 2 0 T 4 0")
    np.testing.assert_allclose(sp.ctrl[1, :2], [[2, 0], [8 / 3, 0]], atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(centre=st.tuples(st.floats(-500, 500), st.floats(-500, 500)),
       radii=st.tuples(st.floats(0.01, 1000), st.floats(0.01, 1000)),
       rotation=st.floats(-360, 360), start=st.floats(-7, 7), sweep=st.floats(-6.2, 6.2),
       relative=st.booleans())
def test_arc_radial_error_on_constructed_ellipse(centre, radii, rotation, start, sweep, relative):
    """Endpoints placed on a known ellipse: the pieces stay within 1e-9 radii of it."""
    (cx, cy), (rx, ry) = centre, radii
    phi = np.radians(rotation)
    c, s = np.cos(phi), np.sin(phi)

    def at(theta):
        x, y = rx * np.cos(theta), ry * np.sin(theta)
        return np.array([cx + c * x - s * y, cy + s * x + c * y])

    p0, p1 = at(start).tolist(), at(start + sweep).tolist()
    assume(np.hypot(p1[0] - p0[0], p1[1] - p0[1]) >= 1e-6 * max(rx, ry))
    target = [p1[0] - p0[0], p1[1] - p0[1]] if relative else p1
    cmd = "a" if relative else "A"
    large, positive = int(abs(sweep) > np.pi), int(sweep > 0)
    d = (f"M{p0[0]!r},{p0[1]!r} {cmd}{rx!r},{ry!r} {rotation!r} {large} {positive} "
         f"{target[0]!r},{target[1]!r}")
    (sp,) = parse_path(d)
    q = cubic_points(sp.cubics(), np.broadcast_to(np.linspace(0, 1, 65), (sp.segment_count, 65)))
    rel = q.reshape(-1, 2) - [cx, cy]
    u = (c * rel[:, 0] + s * rel[:, 1]) / rx
    v = (-s * rel[:, 0] + c * rel[:, 1]) / ry
    # radial error measured along the larger axis scale; rounding of the endpoints
    # (given to 17 digits) moves the centre by a few ulps of the coordinates
    slack = 1e-13 * (np.abs([cx, cy]).max() + max(rx, ry)) / min(rx, ry)
    assert np.max(np.abs(np.hypot(u, v) - 1)) <= ARC_RELATIVE_ERROR + slack


def test_reflection_only_within_curve_type():
    """SVG 1.1: S reflects only after C/S, T only after Q/T (svgelements differs here)."""
    (sp,) = parse_path("M0 0 Q 1 1 2 0 S 3 1 4 0")
    np.testing.assert_allclose(sp.ctrl[1, 0], [2, 0])
    (sp,) = parse_path("M0 0 C 1 1 2 1 2 0 T 4 0")
    np.testing.assert_allclose(sp.ctrl[1, :2], [[2, 0], [8 / 3, 0]], atol=1e-12)


def test_arc_special_cases():
    (sp,) = parse_path("M0 0 A0 5 0 0 1 10 0")
    assert list(sp.kinds) == [LINE]
    (sp,) = parse_path("M5 5 A10 10 0 0 1 5 5 L 6 6")
    assert list(sp.kinds) == [LINE]
    # radii too small: scaled to the half circle over the chord
    (sp,) = parse_path("M0 0 A1 1 0 0 1 10 0")
    q = cubic_points(sp.cubics(), np.full(sp.segment_count, 0.5))
    np.testing.assert_allclose(np.hypot(q[:, 0] - 5, q[:, 1]), 5, atol=1e-8)
    assert np.all(q[:, 1] <= 1e-12)  # sweep 1 (positive angles, y down): passes above


def test_arc_error_formula_and_piece_counts():
    for angle in [0.05, 0.3, np.pi / 2, 2.0]:
        k = 4 / 3 * np.tan(angle / 4)
        ctrl = np.array([[[1, 0], [1, k], [np.cos(angle) + k * np.sin(angle),
                                           np.sin(angle) - k * np.cos(angle)],
                          [np.cos(angle), np.sin(angle)]]])
        t = np.linspace(0, 1, 20001)[None]
        err = np.abs(np.hypot(*cubic_points(ctrl, t)[0].T) - 1).max()
        assert err == pytest.approx(float(arc_error(angle)), rel=1e-3)
    sweeps = np.linspace(1e-3, 2 * np.pi, 200)
    n = arc_piece_counts(sweeps)
    assert np.all(arc_error(sweeps / n) <= ARC_RELATIVE_ERROR)
    assert np.all((n == 1) | (arc_error(sweeps / np.maximum(n - 1, 1)) > ARC_RELATIVE_ERROR))


MALFORMED = [
    ("", 0), ("   ", 3), ("L 10 10", 0), ("10 10", 0), ("M 10", 4), ("M 10 10 L x", 10),
    ("M nan 0", 2), ("M 0 inf", 4), ("M 1e999 0", 2), ("M 0 0 A 1 1 0 2 0 5 5", 14),
    ("M 0 0 L 1 1,", 12), ("M0 0 Z 5", 7), ("M 0,,0", 4), ("M0 0 L1e 2", 7),
    ("M 0 0 X 1 1", 6), ("M,0 0", 1), ("M 0 0 C 1 2 3 4 5", 17), ("M0 0 L 1 1 2", 12),
    ("M 0 0 A 1 1 0 0 1", 17), ("M 0 0 H", 7), ("M0 0 L 1 -", 9),
]


@pytest.mark.parametrize(("d", "pos"), MALFORMED)
def test_malformed(d, pos):
    with pytest.raises(PathDataError) as info:
        parse_path(d, where="/items/0/d")
    message = str(info.value)
    assert message.startswith("/items/0/d: ")
    assert re.search(rf"at character {pos}: expected|at character {pos}: number", message)
    assert info.value.position == pos


def test_error_message_names_the_command():
    with pytest.raises(PathDataError, match=r"at character 10: expected a number after 'L', "
                                            r"got 'x'"):
        parse_path("M 10 10 L x")
    with pytest.raises(PathDataError, match=r"expected a flag \(0 or 1\)"):
        parse_path("M0 0 a1 1 0 2 0 1 1")
    with pytest.raises(PathDataError, match="got 'nan'"):
        parse_path("M0 0 L nan 1")


def test_out_of_range_geometry():
    with pytest.raises(PathDataError, match="out of range"):
        parse_path("M1e308 0 l 1e308 0")
