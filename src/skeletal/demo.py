"""``python -m skeletal.demo EXAMPLES OUT``: every ``EXAMPLES/*.json`` to ``OUT/NAME.svg``
and ``OUT/NAME.png``, then, if there is an ``EXAMPLES/gallery/`` folder, the gallery
to ``OUT/gallery/`` with its ``index.html``; prints the paths written, the gallery's
``index.html`` last."""

from __future__ import annotations

import sys
from pathlib import Path

from skeletal.api import load, save
from skeletal.cli import error_line
from skeletal.errors import SkeletalError
from skeletal.gallery import render_gallery

FORMATS = (".svg", ".png")


def render_examples(examples: Path, out: Path) -> list[Path]:
    """Render every example document; the paths written, in order."""
    sources = sorted(Path(examples).glob("*.json"))
    if not sources:
        raise FileNotFoundError(2, "no example documents (*.json) found", str(examples))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for source in sources:
        document = load(source)
        for fmt in FORMATS:
            target = out / (source.stem + fmt)
            save(document, target)
            written.append(target)
    return written


def render_all(examples: Path, out: Path) -> list[Path]:
    """The examples to ``out`` and ``examples/gallery`` (if any) to ``out/gallery``;
    the paths written."""
    written = render_examples(examples, out)
    gallery = Path(examples) / "gallery"
    if gallery.is_dir():
        written += render_gallery(Path(out) / "gallery", gallery)
    return written


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m skeletal.demo EXAMPLES_DIR OUT_DIR", file=sys.stderr)
        return 2
    try:
        for path in render_all(Path(args[0]), Path(args[1])):
            print(path)
    except (SkeletalError, OSError) as e:
        print(f"skeletal.demo: error: {error_line(e)}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
