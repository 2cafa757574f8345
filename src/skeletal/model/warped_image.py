"""The payload of a deformed image shape: an image drawn as a triangle mesh (DESIGN §2.8).

:mod:`skeletal.deform.image` builds it; the renderers draw it. Coordinates
are page units, texture coordinates pixels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skeletal.model.shapes import ImageShape


def _ro(a: npt.ArrayLike, dtype: npt.DTypeLike) -> np.ndarray:
    out: np.ndarray = np.ascontiguousarray(a, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class WarpedImage:
    """An image drawn as a triangle mesh.

    ``pixels``: RGBA ``uint8`` ``(h, w, 4)``, not premultiplied. ``vertices``
    ``(n, 2)``: page coordinates; ``uv`` ``(n, 2)``: texture coordinates in
    pixels (``0..w`` across, ``0..h`` down); ``triangles`` ``(m, 3)``: vertex
    indices; ``outline`` ``(k,)``: the boundary's vertex indices in ring order
    (the owning shape's ring is ``vertices[outline]``). ``source`` is the
    flesh image, whose ``href`` and rectangle stay known for geometry output.
    """

    pixels: np.ndarray
    vertices: np.ndarray
    uv: np.ndarray
    triangles: np.ndarray
    outline: np.ndarray
    source: ImageShape | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "vertices", _ro(np.reshape(self.vertices, (-1, 2)), np.float64))
        object.__setattr__(self, "uv", _ro(np.reshape(self.uv, (-1, 2)), np.float64))
        object.__setattr__(self, "triangles", _ro(np.reshape(self.triangles, (-1, 3)), np.int64))
        object.__setattr__(self, "outline", _ro(self.outline, np.int64))

    @property
    def href(self) -> str | None:
        return None if self.source is None else self.source.href

    @property
    def x(self) -> float | None:
        return None if self.source is None else self.source.x

    @property
    def y(self) -> float | None:
        return None if self.source is None else self.source.y

    @property
    def width(self) -> float | None:
        return None if self.source is None else self.source.width

    @property
    def height(self) -> float | None:
        return None if self.source is None else self.source.height

    def with_vertices(self, vertices: np.ndarray) -> WarpedImage:
        return WarpedImage(self.pixels, vertices, self.uv, self.triangles, self.outline,
                           self.source)

    def fitted(self, ring: np.ndarray) -> WarpedImage:
        """The mesh moved onto ``ring`` (its shape's current outline).

        A Picture transformed after warping (``Picture.transformed``) moves
        its rings but not this payload: when ``ring`` has the outline's
        vertex count but other coordinates, the affine map taking the outline
        onto it (least squares) is applied to every vertex.
        """
        ring = np.asarray(ring, dtype=np.float64).reshape(-1, 2)
        own = self.vertices[self.outline]
        if len(ring) != len(own) or len(own) < 3:
            return self
        if np.allclose(ring, own, rtol=0.0, atol=1e-9 * (1.0 + float(np.abs(own).max()))):
            return self
        src = np.column_stack([own, np.ones(len(own))])
        m, *_ = np.linalg.lstsq(src, ring, rcond=None)
        moved = np.column_stack([self.vertices, np.ones(len(self.vertices))]) @ m
        return self.with_vertices(moved)



def rectangle_uv(pixels: np.ndarray) -> np.ndarray:
    """Texture coordinates of an image rectangle's ring corners, in ring order."""
    h, w = np.shape(pixels)[:2]
    return np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])
