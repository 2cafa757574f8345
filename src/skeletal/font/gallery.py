"""The fonts of the gallery: the designs of ``examples/fonts`` built as OTF (and the
roman test set as a variable TTF), a CJK font, specimen PNGs and ``fonts.html``."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from skeletal.font import build, load_design
from skeletal.font.cjk import LICENCE_FILE, cjk_design, read_characters, write_licence
from skeletal.font.design import parse_design
from skeletal.font.specimen import specimen_html, write_specimen
from skeletal.io.atomic import write_atomic

PAGE = "fonts.html"
LATIN = ["minim link", "oh him milk"]
#: The variable design and where its masters are shown.
VARIABLE = "roman"
CJK_TEXT = "永字我你好中国人大小\n山水火木日月天地上下"
CAPTIONS = {
    "roman": "Fig. 21, the light design: k i l n o h m from four strokes. Variable: a Regular "
             "and a Bold master differ only in their stroke definitions.",
    "fig21_heavy": "Fig. 21, the heavy design: the same strokes along other paths; the right "
                   "leg of h applies its own definition (an exception).",
    "fig22_shoes": "Fig. 22: only the definition of \"stem\" changed (a shoe instead of a "
                   "bracketed serif); every glyph follows.",
    "fig23_composite": "Fig. 23: 禾 and 日 drawn once and placed in 禾, 日 and 香; placing maps "
                       "the paths, so the stroke weight stays the same.",
}


def render_font_gallery(out: str | os.PathLike, designs: str | os.PathLike, *,
                        cjk_font: str | os.PathLike | None = None,
                        cjk_data: str | os.PathLike | None = None) -> list[Path]:
    """Build every design of ``designs`` into ``out`` with specimens and ``fonts.html``
    (written last). The CJK font is ``cjk_font`` if it exists (copied, with its
    licence), else built from the characters of ``cjk_data`` if given."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written, entries = [], []
    for path in sorted(Path(designs).glob("*.json")):
        design = load_design(path)
        font = build(design, out / f"{path.stem}.otf")
        text = "禾日香" if "composite" in path.stem else "\n".join(LATIN)
        written += [font, write_specimen(out / f"{path.stem}.png", font, text.split("\n"))]
        entry = {"family": design.info["familyName"], "file": font.name, "text": text,
                 "caption": CAPTIONS.get(path.stem, "")}
        if path.stem == VARIABLE and len(design.masters) > 1:
            var = build(design, out / f"{path.stem}-variable.ttf", variable=True)
            written.append(var)
            for m in design.masters[1:]:
                name = f"{path.stem}-{m.name.lower()}.png"
                written.append(write_specimen(out / name, var, LATIN, location=m.location))
            entry.update(file=var.name, variations=[m.location for m in design.masters])
        entries.append(entry)
    cjk = _cjk(out, cjk_font, cjk_data)
    if cjk is not None:
        written += [cjk, out / LICENCE_FILE,
                    write_specimen(out / "cjk.png", cjk, CJK_TEXT.split("\n"))]
        entries.append({"family": "Skeletal Hanzi", "file": cjk.name,
                        "text": CJK_TEXT.replace("\n", ""),
                        "caption": "Every stroke median of hanzi-writer-data applied with one "
                                   "of three brushes. Data: Make Me a Hanzi / Arphic "
                                   "Technology, Arphic Public License (ARPHICPL.TXT)."})
    page = out / PAGE
    write_atomic(page, specimen_html(entries, "skeletal — fonts").encode("utf-8"))
    return written + [page]


def _cjk(out: Path, font: str | os.PathLike | None, data: str | os.PathLike | None):
    if font is not None and Path(font).is_file():
        target = out / Path(font).name
        shutil.copyfile(font, target)
        shutil.copyfile(Path(font).parent / LICENCE_FILE, out / LICENCE_FILE)
        return target
    if data is None or not Path(data).is_dir():
        return None
    design = parse_design(cjk_design(read_characters(data)))
    target = build(design, out / "SkeletalHanzi-sample.otf")
    write_licence(data, out)
    return target
