"""The skia images of pixel arrays live in an explicit cache owned by a render call."""

from __future__ import annotations

import gc

import numpy as np
import pytest
import skia

from skeletal.deform.apply import apply
from skeletal.geometry.path_input import to_subpath
from skeletal.model import Application, Stroke
from skeletal.model.shapes import ImageShape
from skeletal.render import texture
from skeletal.render.raster import render_pdf, render_png
from skeletal.render.svg import picture_to_svg
from skeletal.render.texture import ImageCache, skia_image


def pixels(seed: int, h: int = 6, w: int = 8) -> np.ndarray:
    rgba = np.random.default_rng(seed).integers(0, 256, (h, w, 4), dtype=np.uint8)
    rgba[..., 3] = 255
    return rgba


def picture(px: np.ndarray, copies: int = 3):
    """``copies`` applications of one stroke whose flesh is the image ``px``."""
    stroke = Stroke.create(((0.0, 0.0), (100.0, 0.0)), [ImageShape(px, 0.0, -10.0, 100.0, 20.0)])
    apps = [apply(Application(stroke, to_subpath(f"M 10 {30 + 40 * k} C 60 {k} 120 80 190 "
                                                 f"{30 + 40 * k}"), width=20.0))
            for k in range(copies)]
    return apps[0] + apps[1] + apps[2] if copies == 3 else apps[0]


def decoded(png: bytes) -> np.ndarray:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    assert image is not None
    return image.toarray(colorType=skia.kRGBA_8888_ColorType)


def test_an_image_drawn_by_many_applications_is_converted_once_per_render():
    pic = picture(pixels(1))
    cache = ImageCache()
    render_png(pic, images=cache)
    assert (cache.misses, cache.hits, len(cache)) == (1, 2, 1)


def test_renders_share_images_only_through_the_same_cache():
    pic = picture(pixels(2))
    first, second = ImageCache(), ImageCache()
    render_png(pic, images=first)
    render_png(pic, images=second)  # a cache of its own: converts again
    assert first.misses == second.misses == 1
    render_pdf(pic, images=first)  # the same cache: every image found
    assert first.misses == 1 and first.hits == 2 + 3
    picture_to_svg(pic, images=second)
    assert second.misses == 1 and second.hits == 2 + 3


def test_nothing_is_kept_between_renders_without_a_cache():
    assert not any(isinstance(v, dict) for k, v in vars(texture).items() if not k.startswith("__"))
    pic = picture(pixels(3))
    a, b = render_png(pic), render_png(pic)
    assert a == b


def test_a_shared_cache_draws_the_same_pixels():
    pic = picture(pixels(4))
    cache = ImageCache()
    cached = decoded(render_png(pic, images=cache))
    again = decoded(render_png(pic, images=cache))
    fresh = decoded(render_png(pic))
    assert np.array_equal(cached, fresh) and np.array_equal(again, fresh)


def test_the_cache_is_bounded_and_drops_the_oldest():
    cache = ImageCache(size=2)
    arrays = [pixels(10 + k) for k in range(3)]
    for a in arrays:
        cache.image(a)
    assert len(cache) == 2
    cache.image(arrays[2])
    cache.image(arrays[1])
    assert cache.hits == 2
    cache.image(arrays[0])  # dropped first: converted again
    assert cache.misses == 4 and len(cache) == 2


def test_a_dead_array_is_never_served_for_a_new_one():
    cache = ImageCache()
    a = pixels(20)
    cache.image(a)
    del a
    gc.collect()
    b = pixels(21)  # may reuse the dead array's address
    image = cache.image(b)
    want = skia_image(b).toarray(colorType=skia.kRGBA_8888_ColorType)
    assert np.array_equal(image.toarray(colorType=skia.kRGBA_8888_ColorType), want)
    assert cache.misses == 2


def test_the_cache_holds_at_least_one_image():
    with pytest.raises(ValueError):
        ImageCache(size=0)
