"""``skeletal animate`` outputs: every format's frame k is the static document at k/fps."""

import io
import json
import re
import xml.etree.ElementTree as ET

import imageio.v3 as iio
import numpy as np
import pytest
import resvg_py
import skia

from skeletal.animate.frames import document_at_time, load_animation
from skeletal.animate.render import animate
from skeletal.animate.timeline import document_at
from skeletal.animate.writers import rgb_frame
from skeletal.api import load, render_bytes
from skeletal.cli import main
from skeletal.deform.landing import anchor_landings
from skeletal.geometry.svgpath import parse_path
from skeletal.io.geometry_json import picture_to_geometry

FPS = 10
SVG = "{http://www.w3.org/2000/svg}"


def _static_png(doc, t) -> bytes:
    return render_bytes(load(document_at(doc, t)), ".png")


def _mean_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a.astype(np.float64) - b.astype(np.float64)).mean() / 255.0)


def test_static_render_is_frame_zero(doc, tmp_path):
    path = tmp_path / "doc.json"
    path.write_text(json.dumps(doc))
    assert main(["render", str(path), "-o", str(tmp_path / "still.png")]) == 0
    assert main(["animate", str(path), "-o", str(tmp_path / "frames") + "/"]) == 0
    first = (tmp_path / "frames/frame_00000.png").read_bytes()
    assert (tmp_path / "still.png").read_bytes() == first


def test_frames_folder_holds_each_static_frame(doc, tmp_path):
    assert animate(doc, f"{tmp_path}/out/") == 10
    files = sorted((tmp_path / "out").iterdir())
    assert [f.name for f in files] == [f"frame_{k:05d}.png" for k in range(10)]
    for k in (0, 3, 7):
        assert files[k].read_bytes() == _static_png(doc, k / FPS)


def _gif_frames(data: bytes, delay_ms: int) -> list[np.ndarray]:
    """A GIF's pictures, each repeated for as many frame delays as it is shown (the
    encoder merges identical neighbours into one longer picture)."""
    from PIL import Image, ImageSequence

    out = []
    with Image.open(io.BytesIO(data)) as image:
        for frame in ImageSequence.Iterator(image):
            repeat = frame.info["duration"] / delay_ms
            assert repeat == int(repeat)
            out += [np.asarray(frame.convert("RGB"))] * int(repeat)
    return out


# stated bounds: GIF is palette-exact on these flat colours; H.264 at crf 18 and VP9 at
# crf 24 (yuv420p) stay under 2/255 mean error on them
@pytest.mark.parametrize("ext, bound", [(".gif", 2 / 255), (".mp4", 2 / 255), (".webm", 2 / 255)])
def test_video_frames_match_static_frames(doc, tmp_path, ext, bound):
    # a held pose from 0.4 s to 0.6 s: identical frames must still count as frames
    doc["items"][0]["animate"]["width"] = [[0, 10], [0.4, 30], [0.6, 30], [1, 10]]
    out = tmp_path / f"anim{ext}"
    animate(doc, out, start=0.2, stop=0.8)
    if ext == ".gif":
        frames = _gif_frames(out.read_bytes(), 100)
    else:
        frames = list(iio.imiter(out.read_bytes(), extension=ext, plugin="pyav"))
    assert len(frames) == 6
    for k, frame in zip(range(2, 8), frames, strict=True):
        want = rgb_frame(_static_png(doc, k / FPS))
        got = np.asarray(frame)[: want.shape[0], : want.shape[1], :3]
        error = _mean_error(got, want)
        assert error <= bound, (ext, k)
        # and it is this frame, not a neighbour (outside the held pose)
        if k not in (3, 4, 5):
            assert _mean_error(got, rgb_frame(_static_png(doc, (k + 1) / FPS))) > 2 * error


def _svg_at(root: ET.Element, t: float) -> str:
    """The picture of the SMIL animation at ``t`` seconds, sampled by the rules of SMIL
    (SVG 1.1 §19.2.9): a discrete animation shows the value of the last key time at or
    before the simple time; a linear one, at a key time, that key's value."""
    root = ET.fromstring(ET.tostring(root))
    for parent in list(root.iter()):
        for anim in [c for c in parent if c.tag == SVG + "animate"]:
            times = [float(v) for v in anim.get("keyTimes").split(";")]
            values = anim.get("values").split(";")
            dur = float(anim.get("dur").rstrip("s"))
            tau = (t % dur) / dur
            i = max(j for j, kt in enumerate(times) if kt <= tau + 1e-12)
            if anim.get("calcMode") == "linear":
                assert times[i] == pytest.approx(tau, abs=1e-12), "sampled between keys"
            parent.set(anim.get("attributeName"), values[i])
            parent.remove(anim)
    return ET.tostring(root, encoding="unicode")


def _resvg(svg: str) -> np.ndarray:
    png = resvg_py.svg_to_bytes(svg_string=svg)
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(png))
    return image.toarray(colorType=skia.kRGBA_8888_ColorType)[:, :, :3]


def test_animated_svg_frames_match_static_frames(doc, tmp_path):
    out = tmp_path / "anim.svg"
    animate(doc, out)
    root = ET.fromstring(out.read_bytes())
    animations = list(root.iter(SVG + "animate"))
    assert animations and all(a.get("dur") == "1.0s" for a in animations)
    assert any(a.get("calcMode") == "linear" and a.get("attributeName") == "d"
               for a in animations)
    for k in (0, 4, 9):
        want = rgb_frame(_static_png(doc, k / FPS))
        assert _mean_error(_resvg(_svg_at(root, k / FPS)), want) <= 2 / 255


def test_animated_svg_switches_frames_when_shapes_come_and_go(doc, tmp_path):
    # a backface-hidden square: shown in some frames only
    doc["strokes"]["bar"]["flesh"].append(
        {"type": "polygon", "points": [[40, -5], [60, -5], [60, 5], [40, 5]], "fill": "#f4b400",
         "backface": "hide"})
    doc["items"][0]["animate"]["width"] = [[0, 10], [1, -12]]
    out = tmp_path / "anim.svg"
    animate(doc, out)
    root = ET.fromstring(out.read_bytes())
    groups = [g for g in root if g.tag == SVG + "g"]
    assert len(groups) == 10
    for k in (0, 6):
        svg = _svg_at(root, k / FPS)
        svg = re.sub(r'<(\w+:)?g display="none".*?</(\w+:)?g>', "", svg, flags=re.S)
        want = rgb_frame(_static_png(doc, k / FPS))
        assert _mean_error(_resvg(svg), want) <= 2 / 255


def test_child_lands_on_parent_anchor_origin_in_every_frame(doc):
    animation = load_animation(doc)
    for k in range(10):
        document = document_at_time(animation, k / FPS)
        arm, hand, finger = document.items
        shapes = picture_to_geometry(document.picture(), document.canvas)["shapes"]
        dots = [s for s in shapes if s["type"] == "points"]
        # dots of the arm's flesh: tip (red) then mid; then the hand's own dots
        tip_dot, hand_mid_dot = dots[0]["points"][0], dots[3]["points"][0]
        assert np.allclose(hand.path.start, tip_dot, atol=1e-9)
        assert np.allclose(finger.path.start, hand_mid_dot, atol=1e-9)
        assert np.allclose(anchor_landings(arm, ["tip"])[0], tip_dot, atol=1e-9)


def test_landing_matches_closed_form_on_a_straight_path(doc):
    # straight path along x, DESIGN §2.5: an anchored point p goes to P = K·(p + a·Δ);
    # the anchor-origin itself (p = a) to K·a·(1 + Δ)
    doc["items"] = [{"type": "application", "stroke": "bar", "path": "M 10 50 L 160 50",
                     "width": 8}]
    app = load(doc).items[0]
    s, b, K = 150.0, 100.0, 8 / 20
    delta = (s / b) / K - 1
    got = anchor_landings(app, ["tip", "mid"])
    want = [[10 + K * 100 * (1 + delta), 50], [10 + K * 50 * (1 + delta), 50 + K * 5 * (1 + delta)]]
    assert np.allclose(got, want, atol=1e-9)


def test_move_start_moves_only_the_first_node(doc):
    doc["items"][1]["attach"]["move"] = "start"
    doc["items"][1]["path"] = "M 0 0 L 20 -20 L 40 -20"
    hand = load(doc).items[1]
    nodes = hand.path.nodes()
    assert nodes[1:].tolist() == parse_path("M 0 0 L 20 -20 L 40 -20")[0].nodes()[1:].tolist()
    assert not np.allclose(nodes[0], [0, 0])


def test_interrupted_render_leaves_no_file(doc, tmp_path, monkeypatch):
    import skeletal.animate.writers as writers

    calls = []

    def interrupt(self, job, data):
        calls.append(job.k)
        if len(calls) == 4:
            raise KeyboardInterrupt

    for ext in (".gif", ".mp4", ".svg"):
        calls.clear()
        with monkeypatch.context() as m:
            m.setattr(writers.Writer, "add", interrupt)
            with pytest.raises(KeyboardInterrupt):
                animate(doc, tmp_path / f"anim{ext}")
    assert list(tmp_path.iterdir()) == []


def test_cli_errors_are_one_line_and_exit_2(doc, tmp_path, capsys):
    still = dict(doc)
    del still["timeline"]
    path = tmp_path / "still.json"
    path.write_text(json.dumps(still))
    assert main(["animate", str(path), "-o", str(tmp_path / "a.gif")]) == 2
    assert "timeline" in capsys.readouterr().err
    path.write_text(json.dumps(doc))
    assert main(["animate", str(path), "-o", str(tmp_path / "a.avi")]) == 2
    assert ".avi" in capsys.readouterr().err
    assert main(["animate", str(path), "-o", str(tmp_path / "a.gif"), "--from", "5"]) == 2
    assert "--from" in capsys.readouterr().err
    assert main(["animate", str(path), "-o", str(tmp_path / "a.gif"), "--fps", "1e9"]) == 2
    assert "more than 100000" in capsys.readouterr().err
    doc["items"][0]["animate"]["width"][1][1] = 0
    path.write_text(json.dumps(doc))
    assert main(["animate", str(path), "-o", str(tmp_path / "a.gif")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "/items/0/animate/width/1/1" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["still.json"]
