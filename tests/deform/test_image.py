"""Image flesh as a refined triangle mesh (DESIGN §2.8), against exact maps."""

from __future__ import annotations

import json

import numpy as np
import pytest
import skia

import skeletal
from skeletal.deform.apply import apply, bend_path
from skeletal.deform.bend import prepare
from skeletal.deform.image import grid_mesh
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.geometry.path_input import to_subpath
from skeletal.io.geometry_json import picture_to_geometry
from skeletal.model import Application, PathShape, Stroke, Style
from skeletal.model.shapes import ApplicationShape, ImageShape
from skeletal.model.warped_image import WarpedImage

W_PX, H_PX = 64, 16
BACKBONE = ((0.0, 0.0), (100.0, 0.0))
RECT = (0.0, -12.5, 100.0, 25.0)  # x, y, width, height: the image spans the backbone


def pixels(h=H_PX, w=W_PX):
    rgba = np.zeros((h, w, 4), np.uint8)
    rgba[..., 0] = np.arange(w)[None, :] * 255 // max(w - 1, 1)
    rgba[..., 2] = np.arange(h)[:, None] * 255 // max(h - 1, 1)
    rgba[..., 3] = 255
    return rgba


def image_stroke(px=None, rect=RECT):
    return Stroke.create(BACKBONE, [ImageShape(pixels() if px is None else px, *rect)])


def warped(path, width=40.0, tolerance=0.05, **kw) -> tuple[WarpedImage, object]:
    pic = apply(Application(image_stroke(), to_subpath(path), width=width, tolerance=tolerance,
                            **kw))
    (info,) = pic.shapes
    assert info.kind == "image" and isinstance(info.image, WarpedImage)
    return info.image, pic


def exact_on_arc(centre, radius, start_angle, X, Y):
    """Exact map along a clockwise-on-screen (y down, angle increasing) circular arc:
    arc length ``X`` from the start, lateral ``Y`` along ``N = rot(T)``."""
    a = start_angle + X / radius
    radial = np.column_stack([np.cos(a), np.sin(a)])
    # T = (-sin a, cos a) for increasing angle; N = rot(T) = (-cos a, -sin a): inwards
    return centre + radial * (radius - Y)[:, None]


def sample_points(mesh: WarpedImage, per_triangle=3, seed=1):
    """Random points inside every triangle: (uv, page) by barycentric interpolation."""
    rng = np.random.default_rng(seed)
    m = len(mesh.triangles)
    w = rng.dirichlet(np.ones(3), size=(m, per_triangle))  # (m, k, 3)
    uv = np.einsum("mkv,mvd->mkd", w, mesh.uv[mesh.triangles]).reshape(-1, 2)
    page = np.einsum("mkv,mvd->mkd", w, mesh.vertices[mesh.triangles]).reshape(-1, 2)
    return uv, page


def edge_use(tri):
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    keys, counts = np.unique(e, axis=0, return_counts=True)
    return {tuple(k): int(c) for k, c in zip(keys.tolist(), counts.tolist(), strict=True)}


def assert_conforming(mesh: WarpedImage):
    """No T-junctions or holes: interior edges are shared by two triangles, the boundary
    edges are exactly the outline's, and the triangles tile the texture once."""
    use = edge_use(mesh.triangles)
    ring = mesh.outline
    boundary = {tuple(sorted(p)) for p in zip(ring.tolist(), np.roll(ring, -1).tolist(),
                                               strict=True)}
    assert {e for e, c in use.items() if c == 1} == boundary
    assert all(c in (1, 2) for c in use.values())
    t = mesh.uv[mesh.triangles]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    signed = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    h, w = mesh.pixels.shape[:2]
    assert (signed > 0).all()  # one orientation: no folded texture
    assert signed.sum() == pytest.approx(w * h, rel=1e-9)


# -- straight paths ---------------------------------------------------------------


def test_straight_path_is_two_triangles_at_the_exact_affine_place():
    mesh, pic = warped("M 10 20 L 130 110", width=30)
    assert len(mesh.triangles) == 2
    T = np.array([120.0, 90.0]) / 150.0
    N = np.array([-T[1], T[0]])
    u = mesh.uv[:, 0] / W_PX * 150.0  # arc length
    v = (mesh.uv[:, 1] / H_PX - 0.5) * 30.0  # lateral offset
    expect = np.array([10.0, 20.0]) + u[:, None] * T + v[:, None] * N
    np.testing.assert_allclose(mesh.vertices, expect, atol=1e-9)
    np.testing.assert_allclose(pic.ring(0), mesh.vertices[mesh.outline])
    assert_conforming(mesh)


def test_columns_start_at_the_partition_boundaries():
    mesh, _ = warped("M 0 0 L 60 0 L 60 60 L 120 60", width=20, joint="bevel")
    s = np.unique(mesh.uv[:, 0] / W_PX)
    # the path's interior vertices are at arc lengths 60 and 120 of 180
    for frac in (60 / 180, 120 / 180):
        assert np.min(np.abs(s - frac)) < 1e-12
    assert_conforming(mesh)


# -- curves: accuracy against the exact map ---------------------------------------


@pytest.mark.parametrize("tolerance", [0.05, 0.5])
def test_texture_lands_within_tolerance_of_the_exact_bend(tolerance):
    """Every point of every triangle (not only vertices) is where the exact bend of the
    circle puts that texel, within the tolerance.

    The first and last flattened segments are left out: there the bend uses the
    segment's own end normal, which lags the circle's by half the segment's turn
    (DESIGN §2.3 free ends), for flesh of any kind.
    """
    r, cx, cy = 80.0, 150.0, 150.0
    path = f"M {cx + r} {cy} A {r} {r} 0 0 1 {cx - r} {cy}"  # half circle, angle 0 → π
    app = Application(image_stroke(), to_subpath(path), width=40, tolerance=tolerance)
    mesh = apply(app).shapes[0].image
    ends = bend_path(app).L[[0, -1]]
    uv, page = sample_points(mesh)
    X = uv[:, 0] / W_PX * np.pi * r
    Y = (uv[:, 1] / H_PX - 0.5) * 40.0
    inner = (X > ends[0]) & (X < np.pi * r - ends[1])
    assert inner.mean() > 0.8
    err = np.hypot(*(page - exact_on_arc(np.array([cx, cy]), r, 0.0, X, Y)).T)[inner]
    assert err.max() <= tolerance
    assert err.max() > tolerance / 50  # refined to the tolerance, not far beyond it
    assert_conforming(mesh)


def test_coarser_tolerance_gives_fewer_triangles():
    path = "M 20 150 C 20 20 280 20 280 150"
    fine, _ = warped(path, tolerance=0.02)
    coarse, _ = warped(path, tolerance=0.5)
    assert len(coarse.triangles) < len(fine.triangles) / 3


def test_refinement_is_local_at_a_round_joint():
    """Cells near a joint get finer; the affine first segment (the straight vertex at
    x = 100 ends it with a plain normal) stays one cell: refinement is not global."""
    mesh, _ = warped("M 0 0 L 100 0 L 200 0 L 200 200", width=40, joint="round")
    assert_conforming(mesh)
    s = mesh.uv[:, 0] / W_PX
    t = mesh.uv[:, 1] / H_PX
    far = s < 0.25 - 1e-9  # the first 100 units of 400: one cell, maybe fanned
    assert sorted(t[s == 0]) == [0.0, 1.0] and far.sum() <= 3
    assert len(np.unique(t[np.abs(s - 0.5) < 0.02])) > 8


@pytest.mark.parametrize("path,kw", [
    ("M 20 150 C 20 20 280 20 280 150", {"shear": 30}),
    ("M 20 150 C 20 20 280 20 280 150", {"width_profile": [[0, 0.2], [0.5, 1], [1, -0.5]]}),
    ("M 0 0 L 100 0 L 0 10", {"joint": "mitre"}),  # a hairpin: compressed, never folded
    ("M 0 0 L 100 0 L 100 100 L 0 100", {"joint": "round", "style": "ribbon"}),
])
def test_meshes_are_conforming_and_finite(path, kw):
    mesh, pic = warped(path, **kw)
    assert np.isfinite(mesh.vertices).all()
    assert_conforming(mesh)
    np.testing.assert_allclose(pic.ring(0), mesh.vertices[mesh.outline])


def test_grid_mesh_splits_only_along_the_bent_direction():
    """A thin band bent round a circle needs columns only (its cells stay longer along
    the band than across it, where the map is linear)."""
    bp = prepare(np.column_stack([np.linspace(0, 100, 2), np.zeros(2)]))

    def mapping(rows):
        a = rows[:, 0] / 50.0
        return np.column_stack([np.cos(a), np.sin(a)]) * (100.0 + rows[:, 1:2])

    corners = np.array([[0.0, -1, 1], [100.0, -1, 1], [100.0, 1, 1], [0.0, 1, 1]])
    verts, st, tri, outline = grid_mesh(corners, mapping, lambda r: r[:, 0], bp.S[1:-1], 0.01)
    assert len(np.unique(st[:, 1])) == 2
    assert len(np.unique(st[:, 0])) > 20


# -- pictures -------------------------------------------------------------------------


def test_drawing_order_and_other_shapes_are_kept():
    square = PathShape((Subpath.polyline(np.array([[0, -5], [10, -5], [10, 5], [0, 5.0]]),
                                         closed=True),), Style(fill="red"))
    plain = Stroke.create(BACKBONE, [square, square], thickness=25.0)
    mixed = Stroke.create(BACKBONE, [square, ImageShape(pixels(), *RECT), square])
    path = to_subpath("M 0 0 C 50 -40 100 40 150 0")
    a = apply(Application(plain, path, width=40))
    b = apply(Application(mixed, path, width=40))
    assert [s.kind for s in b.shapes] == ["path", "image", "path"]
    np.testing.assert_allclose(b.ring(0), a.ring(0))
    np.testing.assert_allclose(b.ring(2), a.ring(1))
    mesh = b.shapes[1].image
    np.testing.assert_allclose(b.ring(1), mesh.vertices[mesh.outline])


def test_geometry_output_keeps_the_source_rectangle():
    _, pic = warped("M 0 0 C 50 -40 100 40 150 0")
    (shape,) = picture_to_geometry(pic)["shapes"]
    assert shape["type"] == "image"
    assert (shape["x"], shape["y"], shape["width"], shape["height"]) == RECT
    json.dumps(shape)


def test_backface_hide_does_not_touch_images():
    mesh, pic = warped("M 100 0 L 0 0", width=-30)  # flipped: orientation reverses
    assert pic.shape_count == 1 and len(mesh.triangles) == 2


def test_an_applied_image_bent_again_matches_the_image_placed_directly():
    """Higher order: an image applied along a straight line inside a flesh, then bent,
    lands where the same image placed at that rectangle and bent lands."""
    inner = image_stroke()
    line = to_subpath("M 0 -10 L 100 -10")  # the inner result is the rectangle 0..100 × -20..0
    outer = Stroke.create(BACKBONE, [ApplicationShape("inner", line, {"width": 20.0})],
                          thickness=40.0, scope={"inner": inner})
    direct = Stroke.create(BACKBONE, [ImageShape(pixels(), 0.0, -20.0, 100.0, 20.0)],
                           thickness=40.0)
    curve = to_subpath("M 20 150 C 20 20 280 20 280 150")
    got = apply(Application(outer, curve, width=60)).shapes[0].image
    want = apply(Application(direct, curve, width=60)).shapes[0].image
    assert isinstance(got, WarpedImage)
    assert_conforming(got)
    uv, page = sample_points(got, per_triangle=1)
    # locate the same texels in the directly warped mesh
    tri = want.uv[want.triangles]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    v0, v1 = b - a, c - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    err = []
    for p, q in zip(uv[::7], page[::7], strict=True):
        d = p - a
        l1 = (d[:, 0] * v1[:, 1] - d[:, 1] * v1[:, 0]) / det
        l2 = (v0[:, 0] * d[:, 1] - v0[:, 1] * d[:, 0]) / det
        k = np.flatnonzero((l1 >= -1e-9) & (l2 >= -1e-9) & (l1 + l2 <= 1 + 1e-9))[0]
        w = np.array([1 - l1[k] - l2[k], l1[k], l2[k]])
        err.append(np.hypot(*(w @ want.vertices[want.triangles[k]] - q)))
    assert max(err) < 0.1  # two tolerances (0.05 each way)


def test_fitted_follows_an_affine_transform_of_the_picture():
    mesh, pic = warped("M 0 0 C 50 -40 100 40 150 0")
    m = np.array([[0.5, -0.2, 7.0], [0.3, 1.5, -3.0]])
    moved = pic.transformed(m)
    fitted = mesh.fitted(moved.ring(0))
    np.testing.assert_allclose(fitted.vertices, mesh.vertices @ m[:, :2].T + m[:, 2], atol=1e-9)
    assert mesh.fitted(pic.ring(0)) is mesh


# -- bad input --------------------------------------------------------------------


def _document_with_image(tmp_path, data: bytes):
    (tmp_path / "flesh.png").write_bytes(data)
    doc = {"skeletal": 1, "canvas": {"width": 100, "height": 100},
           "strokes": {"s": {"backbone": [[0, 0], [100, 0]], "flesh": [
               {"type": "image", "href": "flesh.png", "x": 0, "y": -10, "width": 100,
                "height": 20}]}},
           "items": [{"type": "application", "stroke": "s", "path": "M 0 50 L 100 50"}]}
    path = tmp_path / "doc.json"
    path.write_text(json.dumps(doc))
    return path


def _png(w=16, h=16) -> bytes:
    surface = skia.Surface(w, h)
    surface.getCanvas().clear(skia.ColorRED)
    return bytes(surface.makeImageSnapshot().encodeToData())


@pytest.mark.parametrize("data", [b"not a png at all", b"", _png()[:40], _png()[:8] + b"x" * 64],
                         ids=["garbage", "empty", "header only", "signature and junk"])
def test_a_corrupt_png_in_a_flesh_is_a_clear_input_error(tmp_path, data):
    path = _document_with_image(tmp_path, data)
    with pytest.raises(InputError) as info:
        skeletal.load(path)
    text = str(info.value)
    assert "/strokes/s/flesh/0/href" in text and "cannot decode" in text and "flesh.png" in text


def test_a_truncated_png_is_a_clear_input_error(tmp_path):
    png = _png(64, 64)
    path = _document_with_image(tmp_path, png[: len(png) // 2])
    with pytest.raises(InputError, match="cut short"):
        skeletal.load(path)


def test_an_image_with_fill_none_is_still_drawn_in_svg(tmp_path):
    from skeletal.render.svg import picture_to_svg

    path = _document_with_image(tmp_path, _png(32, 8))
    doc = json.loads(path.read_text())
    doc["strokes"]["s"]["flesh"][0]["fill"] = "none"
    doc["strokes"]["s"]["thickness"] = 20
    path.write_text(json.dumps(doc))
    text = picture_to_svg(skeletal.load(path).picture())
    assert text.count("<image") == 1 and "data:image/png;base64," in text
