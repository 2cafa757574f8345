"""The gallery's animations (Figs. 15, 16 and 20 over time) and their place in the gallery."""

import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from skeletal import gallery
from skeletal.animate.frames import document_at_time, load_animation
from skeletal.deform.landing import anchor_landings

from .conftest import DOC

ANIMATIONS = Path(__file__).resolve().parents[2] / "examples" / "gallery" / "animations"


def test_the_gallery_animates_figures_15_16_and_20():
    names = [p.stem for p in gallery.animation_documents()]
    assert [n[:5] for n in names] == ["fig15", "fig16", "fig20"]


@pytest.mark.parametrize("path", sorted(ANIMATIONS.glob("*.json")), ids=lambda p: p.stem)
def test_each_animation_moves(path):
    animation = load_animation(path)
    tl = animation.timeline
    assert tl.frame_count == int(tl.duration * tl.fps)
    first, middle = (document_at_time(animation, t).picture().coords for t in (0, tl.duration / 2))
    assert first.shape != middle.shape or not np.allclose(first, middle)


def test_the_owls_head_rides_on_the_neck_in_every_frame():
    animation = load_animation(ANIMATIONS / "fig20_owl_model.json")
    starts = []
    for k, t in animation.timeline.frames(fps=4):
        _, body, head = document_at_time(animation, t).items
        neck = anchor_landings(body, ["neck"])[0]
        assert np.allclose(head.path.start, neck, atol=1e-9), k
        starts.append(neck)
    assert np.ptp(np.array(starts)[:, 0]) > 10  # the body sways, and the head with it


def test_render_gallery_writes_animations_and_links_them(tmp_path):
    source = tmp_path / "source"
    (source / "animations").mkdir(parents=True)
    data = dict(DOC, title="A test animation", caption="It moves.")
    (source / "animations" / "fig99_moving.json").write_text(json.dumps(data))
    (source / "fig99_still.json").write_text(json.dumps(
        {"skeletal": 1, "title": "Still", "canvas": {"width": 20, "height": 20},
         "items": [{"type": "polygon", "points": [[1, 1], [9, 1], [5, 9]]}]}))
    out = tmp_path / "out"
    written = gallery.render_gallery(out, source, scale=0.5)
    assert out / "fig99_moving.gif" in written and written[-1] == out / "index.html"
    frames = iio.imread(out / "fig99_moving.gif", index=None)
    assert frames.shape[:3] == (10, 60, 100)
    page = (out / "index.html").read_text(encoding="utf-8")
    assert '<img src="fig99_moving.gif"' in page and "A test animation" in page
    thumbs = gallery.write_thumbnails(tmp_path / "thumbs", source, width=50)
    assert tmp_path / "thumbs" / "fig99_moving.gif" in thumbs
    small = iio.imread(tmp_path / "thumbs" / "fig99_moving.gif", index=None)
    assert small.shape[:3] == (gallery.THUMBNAIL_FPS, 30, 50)
