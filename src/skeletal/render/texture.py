"""Texture warping: an image shape's triangle mesh drawn with skia (DESIGN §2.8).

Every triangle is painted with one shared image shader (linear filtering,
linear between mipmap levels, so a minified image is averaged, not aliased)
under the affine map taking its texture coordinates to the page. Measured on
skia-python 144.1 (CPU raster):

- ``drawVertices`` samples without mipmaps (1-px stripes minified 5× keep a
  standard deviation of ~127 levels), and the PDF and SVG canvases drop it.
- Image draws under a matrix do use mipmaps (the same stripes: deviation 0),
  with or without ``withDefaultMipmaps``; each draw picks the level of its
  own matrix.
- A new image shader per triangle costs 0.7 ms to 30 ms (it grows with the
  image); one shader under a per-triangle matrix costs about 10–15 µs per
  triangle (a 64×16 grid, 2,048 triangles: about 25 ms).
- Triangles drawn in texture space under their own matrices leave pinholes:
  a shared vertex is rounded differently by the two matrices. Clipping each
  triangle in page space (one matrix for all) does not.

So each minified triangle is clipped (aliased) to its page triangle and
painted under its own matrix, and the triangles where the image is not
minified, which need no mipmap, are batched into one ``drawVertices`` call
(the same pixels, within one level).

Seams: triangles are filled without anti-aliasing, so triangles sharing an
edge cover every pixel; they are drawn in a layer with the ``src`` blend mode,
so a pixel two triangles claim is still painted once (translucent images are
not doubled), and the layer is masked, anti-aliased, by the outline. Pixels
on the outline whose centres lie outside the mesh are covered by a bleed: a
strip of quads outside every boundary edge, textured with its triangle's own
map (the shader clamps at the image's edges).

Vector output (PDF, SVG) cannot draw triangles seamlessly at every zoom, so
there the mesh is drawn once into a raster covering the outline's bounding
box (:func:`mesh_raster`) and placed clipped to the outline.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
import skia

from skeletal.limits import charge
from skeletal.model.paint import MeshPaint
from skeletal.model.picture import Picture
from skeletal.model.shapes import ImageShape
from skeletal.model.warped_image import WarpedImage, rectangle_uv
from skeletal.render.shaders import gradient_shader

#: Filtering of every image draw: bilinear, and linear between mipmap levels.
SAMPLING = skia.SamplingOptions(skia.FilterMode.kLinear, skia.MipmapMode.kLinear)

#: Bleed outside the outline on raster devices, in device pixels.
BLEED = 1.0

#: Raster pixels per page unit of a warped image for vector output, at least (a
#: magnified image is rasterised this finely, enough for a 2× display at 1:1 zoom).
MIN_DENSITY = 2.0
#: Largest side and area (pixels) of the raster embedded in vector output.
MAX_RASTER_SIDE = 4096
MAX_RASTER_PIXELS = 1 << 24
#: Bleed outside the outline in the raster for vector output, in raster pixels.
RASTER_BLEED = 2.0

#: Triangles whose page area is below this (page units²) cover nothing and are skipped.
_DEGENERATE = 1e-12
#: Vertex bleed offsets are at most this many times the bleed (sharp outline corners).
_MITRE = 4.0
#: Images an :class:`ImageCache` holds by default.
IMAGE_CACHE_SIZE = 8
#: Vertices per ``drawVertices`` call (three per triangle).
_VERTEX_CHUNK = 3 << 14

#: Largest side (pixels) of the raster a bent gradient is sampled from.
MAX_GRADIENT_SIDE = 2048


def mesh_of(picture: Picture, s: int) -> WarpedImage | None:
    """Shape ``s``'s image as a mesh on its current ring, or ``None`` if it has no pixels.

    A warped payload is moved onto its ring (see :meth:`WarpedImage.fitted`);
    a plain :class:`ImageShape` on the page is two triangles on its four corners.
    """
    image = picture.shapes[s].image
    rings = [r for r, _ in picture.rings_of(s)]
    if len(rings) != 1:
        return None
    ring = rings[0]
    if isinstance(image, WarpedImage):
        mesh = image.fitted(ring)
    elif isinstance(image, ImageShape) and len(ring) == 4:
        mesh = WarpedImage(image.pixels, ring, rectangle_uv(image.pixels),
                           np.array([[0, 1, 2], [0, 2, 3]]), np.arange(4), image)
    else:
        return None
    pixels = np.asarray(mesh.pixels)
    if pixels.ndim != 3 or pixels.shape[2] != 4 or 0 in pixels.shape or not len(mesh.triangles):
        return None
    if not np.isfinite(mesh.vertices).all():
        return None
    return mesh


class ImageCache:
    """The skia images of pixel arrays, each converted once while its array lives.

    One render call owns one (``render_png``, ``render_pdf`` and ``picture_to_svg``
    make a fresh cache unless given one), so a flesh image drawn by many
    applications is converted once per render and nothing outlives the call;
    renders given the same cache share its images. Entries are keyed by the
    array's identity, checked through a weak reference (a dead array's entry is
    never returned, and a new array at the same address gets its own). At most
    ``size`` images are held; a new one past that drops the oldest.
    """

    def __init__(self, size: int = IMAGE_CACHE_SIZE) -> None:
        if size < 1:
            raise ValueError(f"an image cache holds at least one image, got {size}")
        self.size = size
        self._images: dict[int, tuple[weakref.ref[np.ndarray], skia.Image]] = {}
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._images)

    def image(self, pixels: np.ndarray) -> skia.Image:
        """:func:`skia_image` of ``pixels``, from the cache when it holds that array."""
        key = id(pixels)
        hit = self._images.get(key)
        if hit is not None and hit[0]() is pixels:
            self.hits += 1
            return hit[1]
        self.misses += 1
        image = skia_image(pixels)
        try:
            ref = weakref.ref(pixels)
        except TypeError:  # not weakly referenceable: not memoised
            return image
        self._images.pop(key, None)
        while len(self._images) >= self.size:
            del self._images[next(iter(self._images))]
        self._images[key] = (ref, image)
        return image


def skia_image(pixels: np.ndarray) -> skia.Image:
    """The premultiplied, mipmapped skia image of RGBA ``uint8`` pixels (not memoised:
    see :class:`ImageCache`)."""
    rgba = np.asarray(pixels, dtype=np.uint8)
    alpha = rgba[..., 3:4].astype(np.uint16)
    premul = rgba.copy()
    premul[..., :3] = ((rgba[..., :3].astype(np.uint16) * alpha + 127) // 255).astype(np.uint8)
    return skia.Image.fromarray(np.ascontiguousarray(premul), colorType=skia.kRGBA_8888_ColorType,
                                alphaType=skia.kPremul_AlphaType).withDefaultMipmaps()


def outline_path(mesh: WarpedImage) -> skia.Path:
    path = skia.Path()
    ring = mesh.vertices[mesh.outline]
    path.addPoly(list(map(skia.Point, ring[:, 0].tolist(), ring[:, 1].tolist())), True)
    return path


def _affine(mesh: WarpedImage) -> tuple[np.ndarray, np.ndarray]:
    """Per triangle the 2×3 map texture → page, ``(m, 2, 3)``, and which triangles to draw."""
    tri = mesh.triangles
    uv, page = mesh.uv[tri], mesh.vertices[tri]  # (m, 3, 2)
    du = uv[:, 1:] - uv[:, :1]  # (m, 2, 2): rows are the two edge vectors
    dp = page[:, 1:] - page[:, :1]
    det_uv = du[:, 0, 0] * du[:, 1, 1] - du[:, 0, 1] * du[:, 1, 0]
    area = 0.5 * np.abs(dp[:, 0, 0] * dp[:, 1, 1] - dp[:, 0, 1] * dp[:, 1, 0])
    ok = (np.abs(det_uv) > 1e-12) & (area > _DEGENERATE)
    safe = np.where(ok, det_uv, 1.0)
    inv = np.stack([np.stack([du[:, 1, 1], -du[:, 0, 1]], 1),
                    np.stack([-du[:, 1, 0], du[:, 0, 0]], 1)], 1) / safe[:, None, None]
    lin = np.einsum("mik,mkj->mji", inv, dp)  # page = lin @ (uv - uv0) + page0
    off = page[:, 0] - np.einsum("mij,mj->mi", lin, uv[:, 0])
    return np.concatenate([lin, off[:, :, None]], axis=2), ok


def _bleed(mesh: WarpedImage, width: float):
    """Quads outside every boundary edge (page ``(k, 4, 2)``) and the triangle owning each."""
    outline = mesh.outline
    ring = mesh.vertices[outline]
    k = len(ring)
    if k < 3 or width <= 0:
        return np.zeros((0, 4, 2)), np.zeros(0, np.int64)
    nxt = np.roll(np.arange(k), -1)
    edge = ring[nxt] - ring
    length = np.hypot(edge[:, 0], edge[:, 1])
    x, y = ring[:, 0], ring[:, 1]
    orient = 1.0 if np.sum(x * y[nxt] - x[nxt] * y) >= 0 else -1.0
    # outward normal of a clockwise (positive-area, y-down) ring is rot(-T) = (T.y, -T.x)
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = orient * np.column_stack([edge[:, 1], -edge[:, 0]]) / length[:, None]
    normal = np.nan_to_num(normal)
    prev = np.roll(np.arange(k), 1)
    mitre = normal + normal[prev]
    dot = np.einsum("ij,ij->i", mitre, normal)
    with np.errstate(invalid="ignore", divide="ignore"):
        mitre = mitre / dot[:, None]
    mitre = np.nan_to_num(mitre)
    reach = np.hypot(mitre[:, 0], mitre[:, 1])
    mitre *= (np.minimum(reach, _MITRE) / np.where(reach > 0, reach, 1.0))[:, None]
    pushed = ring + width * mitre
    quads = np.stack([ring, ring[nxt], pushed[nxt], pushed], axis=1)
    # the triangle that owns every boundary edge
    tri = mesh.triangles
    n = len(mesh.vertices)
    pairs = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    keys = np.minimum(pairs[:, 0], pairs[:, 1]) * n + np.maximum(pairs[:, 0], pairs[:, 1])
    owner = np.tile(np.arange(len(tri)), 3)
    order = np.argsort(keys, kind="stable")
    keys, owner = keys[order], owner[order]
    want = np.minimum(outline, outline[nxt]) * n + np.maximum(outline, outline[nxt])
    at = np.clip(np.searchsorted(keys, want), 0, max(len(keys) - 1, 0))
    found = (keys[at] == want) & (length > 0)
    return quads[found], owner[at[found]]


def _device_scale(sk: skia.Canvas) -> float:
    m = sk.getTotalMatrix()
    det = m.getScaleX() * m.getScaleY() - m.getSkewX() * m.getSkewY()
    return math.sqrt(abs(det)) or 1.0


def _min_stretch(lin: np.ndarray) -> np.ndarray:
    """Smallest singular value of every 2×2 matrix ``(m, 2, 2)``."""
    f = np.einsum("mij,mij->m", lin, lin)
    det = lin[:, 0, 0] * lin[:, 1, 1] - lin[:, 0, 1] * lin[:, 1, 0]
    return np.sqrt(np.maximum(0.5 * (f - np.sqrt(np.maximum(f * f - 4 * det * det, 0.0))), 0.0))


def _points(xy: np.ndarray) -> list:
    return list(map(skia.Point, xy[:, 0].tolist(), xy[:, 1].tolist()))


def _draw_each(sk: skia.Canvas, paint: skia.Paint, maps: list, owners: np.ndarray,
               polys: np.ndarray) -> None:
    """Page polygons ``(k, n, 2)``, each clipped (aliased) and painted under its owner's
    texture map (``maps``: flat 2×3s).

    The clip is given in page coordinates under the canvas's own matrix, so a
    vertex shared by two triangles lands on exactly the same device point for
    both (drawing each texture-space triangle under its own matrix rounds the
    shared vertex differently and leaves pinholes).
    """
    n = polys.shape[1] if polys.ndim == 3 else 0
    flat = polys.ravel().tolist()
    point = skia.Point
    intersect = skia.ClipOp.kIntersect
    for k, t in enumerate(owners.tolist()):
        a, c, e, b, d, f = maps[6 * t:6 * t + 6]
        xy = flat[2 * n * k:2 * n * (k + 1)]
        path = skia.Path()
        path.addPoly([point(xy[i], xy[i + 1]) for i in range(0, 2 * n, 2)], True)
        sk.save()
        sk.clipPath(path, intersect, False)
        sk.concat(skia.Matrix.MakeAll(a, c, e, b, d, f, 0.0, 0.0, 1.0))
        sk.drawPaint(paint)
        sk.restore()


def draw_mesh(sk: skia.Canvas, mesh: WarpedImage, opacity: float = 1.0, *, clip: bool = True,
              bleed: float = BLEED, images: ImageCache | None = None) -> None:
    """Paint ``mesh`` on a raster canvas in its current (page) coordinates.

    ``clip`` masks the result by the outline with anti-aliasing; ``bleed``
    (device pixels) is how far the texture reaches past the outline; ``images``
    holds the converted pixels (none: converted for this call only).
    Triangles are painted into a layer with the ``src`` blend mode, so a pixel
    claimed by two triangles (a vertex exactly on a pixel centre) is painted
    once; the layer is composited once, with ``opacity``. Triangles where the
    image is not minified (at most one texel per device pixel in every
    direction) need no mipmap and are drawn in one ``drawVertices`` call, with
    the same pixels as one by one; the others one by one under their own
    matrix, so that each gets its mipmap level.
    """
    maps, ok = _affine(mesh)
    image = skia_image(mesh.pixels) if images is None else images.image(mesh.pixels)
    # (``Paint.setShader`` costs time in proportion to the image: 150 ms at 4096×1024;
    # the constructor's keyword does not)
    paint = skia.Paint(
        Shader=image.makeShader(skia.TileMode.kClamp, skia.TileMode.kClamp, SAMPLING),
        AntiAlias=False)
    paint.setBlendMode(skia.BlendMode.kSrc)
    outline = outline_path(mesh)
    ctm = sk.getTotalMatrix()
    device = np.array([[ctm.getScaleX(), ctm.getSkewX()], [ctm.getSkewY(), ctm.getScaleY()]])
    scale = _device_scale(sk)
    layer = skia.Paint()
    layer.setAlphaf(opacity)
    pad = (bleed + 1.0) / scale
    sk.saveLayer(outline.computeTightBounds().makeOutset(pad, pad), layer)
    # the bleed quads in texture space, mapped back through their triangles' maps
    tri = np.flatnonzero(ok)
    quads, owner = _bleed(mesh, bleed / scale)
    keep = ok[owner]
    quads, owner = quads[keep], owner[keep]
    lin, off = maps[owner, :, :2], maps[owner, :, 2]
    inv = np.linalg.inv(lin) if len(owner) else np.zeros((0, 2, 2))
    quad_uv = np.einsum("kij,kvj->kvi", inv, quads - off[:, None, :])
    # magnified or 1:1 everywhere: the device map's smallest stretch is at least one
    stretch = _min_stretch(np.einsum("ij,mjk->mik", device, maps[:, :, :2]))
    batch = stretch >= 1.0 - 1e-9
    bt, bq = batch[tri], batch[owner]
    page = np.concatenate([mesh.vertices[mesh.triangles[tri[bt]]].reshape(-1, 2),
                           quads[bq][:, [0, 1, 2, 0, 2, 3]].reshape(-1, 2)])
    tex = np.concatenate([mesh.uv[mesh.triangles[tri[bt]]].reshape(-1, 2),
                          quad_uv[bq][:, [0, 1, 2, 0, 2, 3]].reshape(-1, 2)])
    for i in range(0, len(page), _VERTEX_CHUNK):
        sk.drawVertices(skia.Vertices(skia.Vertices.kTriangles_VertexMode,
                                      _points(page[i:i + _VERTEX_CHUNK]),
                                      _points(tex[i:i + _VERTEX_CHUNK])), paint)
    flat = maps.ravel().tolist()
    _draw_each(sk, paint, flat, owner[~bq], quads[~bq])
    _draw_each(sk, paint, flat, tri[~bt], mesh.vertices[mesh.triangles[tri[~bt]]])
    if clip:
        # keep the layer by the outline's coverage: clear outside, scale edge pixels
        outline.setFillType(skia.PathFillType.kInverseWinding)
        mask = skia.Paint(AntiAlias=True)
        mask.setBlendMode(skia.BlendMode.kDstOut)
        sk.drawPath(outline, mask)
    sk.restore()


# -- one raster for vector output ----------------------------------------------------


def raster_density(mesh: WarpedImage) -> float:
    """Raster pixels per page unit for the mesh in vector output.

    The image's mean resolution on the page (the square root of its pixel
    count over the mesh's page area), so a minified image keeps its own
    detail, but at least ``MIN_DENSITY``; then lowered so that the outline's
    bounding box fits ``MAX_RASTER_SIDE`` and ``MAX_RASTER_PIXELS``.
    """
    h, w = mesh.pixels.shape[:2]
    p = mesh.vertices[mesh.triangles]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * float(np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum())
    density = MIN_DENSITY if area <= 0 else max(MIN_DENSITY, math.sqrt(w * h / area))
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    bw, bh = (float(v) for v in (hi - lo))
    side = max(bw, bh, 1e-9)
    density = min(density, MAX_RASTER_SIDE / side)
    if bw * bh > 0:
        density = min(density, math.sqrt(MAX_RASTER_PIXELS / (bw * bh)))
    return density


def mesh_raster(mesh: WarpedImage, images: ImageCache | None = None
                ) -> tuple[skia.Image, tuple[float, float, float, float]]:
    """The mesh drawn once (not clipped, bleeding ``RASTER_BLEED`` pixels past its outline)
    into a raster; returns the image and the page box ``(x, y, width, height)`` it fills.
    ``images`` as for :func:`draw_mesh`."""
    density = raster_density(mesh)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    pad = (RASTER_BLEED + 1.0) / density
    x0, y0 = float(lo[0]) - pad, float(lo[1]) - pad
    pw = max(1, min(MAX_RASTER_SIDE + 8, math.ceil((float(hi[0]) + pad - x0) * density)))
    ph = max(1, min(MAX_RASTER_SIDE + 8, math.ceil((float(hi[1]) + pad - y0) * density)))
    charge(pw * ph, "pixels", None, "the raster of a bent image")
    surface = skia.Surface(pw, ph)
    sk = surface.getCanvas()
    sk.clear(skia.ColorTRANSPARENT)
    sk.scale(density, density)
    sk.translate(-x0, -y0)
    draw_mesh(sk, mesh, clip=False, bleed=RASTER_BLEED, images=images)
    return surface.makeImageSnapshot(), (x0, y0, pw / density, ph / density)


def draw_mesh_vector(sk: skia.Canvas, mesh: WarpedImage, opacity: float = 1.0,
                     images: ImageCache | None = None) -> None:
    """Paint ``mesh`` on a vector canvas (PDF): one raster, clipped to the outline;
    ``images`` as for :func:`draw_mesh`."""
    image, (x, y, w, h) = mesh_raster(mesh, images)
    paint = skia.Paint(AntiAlias=True)
    paint.setAlphaf(opacity)
    sk.save()
    sk.clipPath(outline_path(mesh), skia.ClipOp.kIntersect, True)
    sk.drawImageRect(image, skia.Rect.MakeXYWH(x, y, w, h), SAMPLING, paint)
    sk.restore()


# -- bent gradients ----------------------------------------------------------------


def gradient_image(paint: MeshPaint, density: float) -> WarpedImage:
    """The bent gradient as a warped image: the gradient rasterised in its source
    coordinates at ``density`` pixels per page unit (mean, over the mesh), at most
    ``MAX_GRADIENT_SIDE`` pixels a side, and drawn through the mesh.

    Colour error: bilinear sampling of the exact gradient at least as fine as
    the page pixels, so within 8-bit rounding along straight ramps (about
    1/255); at most one pixel's colour change at stop kinks and for radial
    gradients.
    """
    src = paint.source
    lo, hi = src.min(axis=0), src.max(axis=0)
    p, q = paint.vertices[paint.triangles], src[paint.triangles]

    def area(t):
        d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
        return float(np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum())

    stretch = math.sqrt(area(p) / area(q)) if area(q) > 0 else 1.0
    per_unit = max(density * stretch, 1e-9)
    size = np.maximum(hi - lo, 1e-12)
    per_unit = min(per_unit, MAX_GRADIENT_SIDE / float(size.max()))
    pw, ph = (max(2, math.ceil(float(v) * per_unit) + 2) for v in size)
    surface = skia.Surface(pw, ph)
    sk = surface.getCanvas()
    sk.scale(per_unit, per_unit)
    sk.translate(-float(lo[0]) + 1.0 / per_unit, -float(lo[1]) + 1.0 / per_unit)
    sk.drawPaint(skia.Paint(Shader=gradient_shader(paint.gradient)))
    pixels = surface.makeImageSnapshot().toarray(colorType=skia.kRGBA_8888_ColorType,
                                                 alphaType=skia.kUnpremul_AlphaType)
    uv = (src - lo) * per_unit + 1.0
    return WarpedImage(np.ascontiguousarray(pixels), paint.vertices, uv, paint.triangles,
                       paint.outline)
