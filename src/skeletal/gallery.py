"""The gallery: every figure of the paper, reproduced from documents.

The documents live in ``examples/gallery/`` of the source tree (``figNN_*.json``,
each with a ``title`` and a ``caption``). :func:`render_gallery` draws every one
to ``NAME.svg`` and ``NAME.png`` and writes an ``index.html`` that shows each
figure with its title, caption and the document that made it. Figures are in
file-name order. Everything is rendered in memory first and only then written
(atomically, file by file), so a bad document leaves no new files behind.
"""

from __future__ import annotations

import html
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from skeletal.animate.render import animate
from skeletal.api import load, render_bytes
from skeletal.defaults import TOLERANCE
from skeletal.io.atomic import write_atomic

#: Where the gallery documents are, relative to the repository root.
GALLERY_PATH = Path("examples") / "gallery"
#: Environment variable naming another folder of gallery documents.
GALLERY_ENV = "SKELETAL_GALLERY"
FORMATS = (".svg", ".png")
INDEX = "index.html"
#: Size budget of one thumbnail PNG, in bytes.
THUMBNAIL_BYTES = 30_000
#: Subfolder of the gallery holding animated documents (``figNN_*.json`` with a
#: ``timeline``), drawn as GIFs.
ANIMATIONS = "animations"
#: Frames per second of animated thumbnails (fewer frames, smaller files).
THUMBNAIL_FPS = 6


@dataclass(frozen=True)
class Figure:
    """One rendered gallery document: its file ``name`` (without ``.json``), texts,
    canvas, the document's own text and the rendered files' bytes by extension."""

    name: str
    title: str
    caption: str
    canvas: dict
    source_text: str
    files: dict[str, bytes]


def gallery_dir() -> Path:
    """The folder of gallery documents: ``$SKELETAL_GALLERY`` if set, else
    ``examples/gallery`` of the source tree this package was installed from
    (``pip install -e .``)."""
    env = os.environ.get(GALLERY_ENV)
    if env:
        return Path(env)
    root = Path(__file__).resolve().parents[2]  # src/skeletal/gallery.py -> the repository
    candidate = root / GALLERY_PATH
    if candidate.is_dir():
        return candidate
    raise FileNotFoundError(2, f"no gallery documents here (an installed copy without its "
                               f"source tree? set {GALLERY_ENV} or use --source)", str(candidate))


def documents(source: str | os.PathLike | None = None) -> list[Path]:
    """The gallery documents (``*.json``) of ``source`` (default :func:`gallery_dir`),
    sorted by file name."""
    folder = gallery_dir() if source is None else Path(source)
    if not folder.is_dir():
        raise FileNotFoundError(2, "not a folder of gallery documents", str(folder))
    paths = sorted(folder.glob("*.json"), key=lambda p: p.name)
    if not paths:
        raise FileNotFoundError(2, "no gallery documents (*.json) found", str(folder))
    return paths


def animation_documents(source: str | os.PathLike | None = None) -> list[Path]:
    """The animated gallery documents (``animations/*.json`` of the gallery folder),
    sorted by file name; none if there is no such folder."""
    folder = (gallery_dir() if source is None else Path(source)) / ANIMATIONS
    return sorted(folder.glob("*.json"), key=lambda p: p.name) if folder.is_dir() else []


def render_figure(path: str | os.PathLike, *, scale: float = 1.0, tolerance: float = TOLERANCE,
                  formats=FORMATS) -> Figure:
    """One gallery document rendered to ``formats`` (bytes, nothing written).

    ``scale`` multiplies PNG pixels; ``tolerance`` (page units) bounds flattening,
    bending and SVG curve fitting. The picture is computed once for all formats.
    """
    path = Path(path)
    document = load(path)
    picture = document.picture(tolerance)
    files = {fmt: render_bytes(picture, fmt, tolerance=tolerance, scale=scale,
                               canvas=document.canvas) for fmt in formats}
    text = path.read_text(encoding="utf-8-sig")
    return Figure(path.stem, document.title or path.stem, document.caption or "",
                  dict(document.canvas), text, files)


def render_gallery(out: str | os.PathLike, source: str | os.PathLike | None = None, *,
                   scale: float = 1.0, tolerance: float = TOLERANCE) -> list[Path]:
    """Every gallery document to ``out/NAME.svg`` and ``out/NAME.png``, then
    ``out/index.html``; the paths written, the index last."""
    figures = [render_figure(p, scale=scale, tolerance=tolerance) for p in documents(source)]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for figure in figures:
        for fmt, data in figure.files.items():
            written.append(_write(out / (figure.name + fmt), data))
    fonts = _fonts(out, gallery_dir() if source is None else Path(source))
    written += fonts
    animations = []
    for path in animation_documents(source):
        animate(path, out / (path.stem + ".gif"), scale=scale, tolerance=tolerance)
        written.append(out / (path.stem + ".gif"))
        document = load(path)
        animations.append(Figure(path.stem, document.title or path.stem, document.caption or "",
                                 dict(document.canvas), path.read_text(encoding="utf-8-sig"),
                                 {".gif": b""}))
    specimens = [p.name for p in fonts if p.suffix == ".png"]
    written.append(_write(out / INDEX, index_html(figures, animations, specimens)
                          .encode("utf-8")))
    return written


def _fonts(out: Path, source: Path) -> list[Path]:
    """The font designs beside the gallery (``examples/fonts``) built into ``out/fonts``."""
    designs = source.parent / "fonts"
    if not designs.is_dir():
        return []
    from skeletal.font.gallery import render_font_gallery

    root = source.parent.parent
    return render_font_gallery(out / "fonts", designs,
                               cjk_font=root / "build" / "cjk" / "SkeletalHanzi.otf",
                               cjk_data=root / "tests" / "data" / "hanzi")


def write_thumbnails(out: str | os.PathLike, source: str | os.PathLike | None = None, *,
                     width: float = 240, tolerance: float = 0.25,
                     max_bytes: int = THUMBNAIL_BYTES) -> list[Path]:
    """A PNG of every gallery document, ``width`` pixels wide, to ``out/NAME.png``.

    A thumbnail larger than ``max_bytes`` (noisy ones: IFS point clouds) has its
    colour channels posterized, in ever coarser steps, until it fits or the step
    reaches 32 levels.
    """
    thumbs = []
    for path in documents(source):
        scale = width / float(load(path).canvas.get("width", width))
        fig = render_figure(path, scale=scale, tolerance=tolerance, formats=(".png",))
        thumbs.append((fig.name, _within(fig.files[".png"], max_bytes)))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [_write(out / (name + ".png"), data) for name, data in thumbs]
    for path in animation_documents(source):
        scale = width / float(load(path).canvas.get("width", width))
        animate(path, out / (path.stem + ".gif"), scale=scale, tolerance=tolerance,
                fps=THUMBNAIL_FPS)
        written.append(out / (path.stem + ".gif"))
    return written


def _within(png: bytes, max_bytes: int) -> bytes:
    """``png`` itself if it is small enough, else posterized until it is (see above)."""
    if len(png) <= max_bytes:
        return png
    import numpy as np
    import skia

    rgba = skia.Image.MakeFromEncoded(png).toarray(colorType=skia.kRGBA_8888_ColorType)
    for step in (4, 8):
        levels = (rgba.astype(np.int32) // step) * step + step // 2
        levels[..., 3] = rgba[..., 3]
        image = skia.Image.fromarray(np.clip(levels, 0, 255).astype(np.uint8),
                                     colorType=skia.kRGBA_8888_ColorType)
        data = bytes(image.encodeToData())
        if len(data) <= max_bytes:
            break
    return data


def _write(path: Path, data: bytes) -> Path:
    try:
        write_atomic(path, data)
    except OSError as e:
        raise OSError(e.errno, e.strerror or str(e), str(path)) from e
    return path


# -- the index page ------------------------------------------------------------------

_STYLE = """
body { font: 16px/1.45 system-ui, sans-serif; color: #222; background: #f6f5f2;
       margin: 0 auto; max-width: 1000px; padding: 1em 1.5em 4em; }
h1 { font-weight: 600; }
nav ol { columns: 2; padding-left: 1.5em; }
figure { background: #fff; margin: 2.5em 0; padding: 1em 1.2em; border-radius: 6px;
         box-shadow: 0 1px 3px rgba(0, 0, 0, .12); }
figure h2 { font-size: 1.15em; margin: 0 0 .6em; }
figure img { display: block; max-width: 100%; height: auto; border: 1px solid #e4e2dc; }
figcaption { margin: .7em 0; }
.files { font-size: .9em; color: #666; }
details { margin-top: .6em; }
summary { cursor: pointer; color: #555; }
pre { background: #f3f2ee; padding: .8em; overflow: auto; max-height: 28em;
      font-size: 12px; line-height: 1.35; }
"""


def index_html(figures: Sequence[Figure], animations: Sequence[Figure] = (),
               fonts: Sequence[str] = ()) -> str:
    """The gallery page: every figure's PNG with its title, caption, files and document,
    then every animation's GIF likewise, then the font specimens ``fonts`` (PNG file
    names below ``fonts/``) with a link to ``fonts/fonts.html``."""
    e = html.escape
    toc = "\n".join(f'<li><a href="#{e(f.name)}">{e(f.title)}</a></li>' for f in figures)
    parts = [
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        "<title>Skeletal strokes — the gallery</title>\n"
        f"<style>{_STYLE}</style>\n</head>\n<body>\n"
        "<h1>Skeletal strokes — the gallery</h1>\n"
        "<p>The figures of Hsu, Lee &amp; Wiseman, <i>Skeletal Strokes</i> (1993), "
        "redrawn from documents in <code>examples/gallery/</code>. Each picture is "
        "rendered from the JSON document shown below it.</p>\n"
        f"<nav><ol>\n{toc}\n</ol></nav>\n"
    ]
    for f in figures:
        width = f.canvas.get("width")
        height = f.canvas.get("height")
        size = f' width="{width:g}" height="{height:g}"' if width and height else ""
        parts.append(
            f'<figure id="{e(f.name)}">\n<h2>{e(f.title)}</h2>\n'
            f'<a href="{e(f.name)}.svg"><img src="{e(f.name)}.png"{size} '
            f'alt="{e(f.title)}"></a>\n'
            f"<figcaption>{e(f.caption)}</figcaption>\n"
            f'<div class="files"><a href="{e(f.name)}.svg">{e(f.name)}.svg</a> · '
            f'<a href="{e(f.name)}.png">{e(f.name)}.png</a></div>\n'
            f"<details><summary>The document: {e(f.name)}.json</summary>\n"
            f"<pre><code>{e(f.source_text)}</code></pre>\n</details>\n</figure>\n"
        )
    if animations:
        parts.append("<h1 id=\"animations\">Animations</h1>\n<p>Documents with a "
                     "<code>timeline</code> in <code>examples/gallery/animations/</code>, "
                     "rendered by <code>skeletal animate</code>.</p>\n")
    for f in animations:
        parts.append(
            f'<figure id="{e(f.name)}">\n<h2>{e(f.title)}</h2>\n'
            f'<img src="{e(f.name)}.gif"{_size(f)} alt="{e(f.title)}">\n'
            f"<figcaption>{e(f.caption)}</figcaption>\n"
            f'<div class="files"><a href="{e(f.name)}.gif">{e(f.name)}.gif</a></div>\n'
            f"<details><summary>The document: {e(f.name)}.json</summary>\n"
            f"<pre><code>{e(f.source_text)}</code></pre>\n</details>\n</figure>\n"
        )
    if fonts:
        parts.append("<h1 id=\"fonts\">Fonts</h1>\n<p>Figs. 21–23 as real fonts, built by "
                     "<code>skeletal font</code> from the designs in <code>examples/fonts/"
                     "</code>, and a CJK font: <a href=\"fonts/fonts.html\">the specimen "
                     "page</a> uses them through <code>@font-face</code>.</p>\n")
        parts += [f'<figure><a href="fonts/fonts.html"><img src="fonts/{e(name)}" '
                  f'alt="{e(name)}"></a>\n<div class="files">{e(name)}</div></figure>\n'
                  for name in fonts]
    parts.append("</body>\n</html>\n")
    return "".join(parts)


def _size(f: Figure) -> str:
    width, height = f.canvas.get("width"), f.canvas.get("height")
    return f' width="{width:g}" height="{height:g}"' if width and height else ""
