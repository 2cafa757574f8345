"""The font gallery: Figs. 21-23 as fonts, specimens of the Latin test set, its Bold
master and the CJK font, and a page that uses every font through @font-face."""

import re
import shutil
from pathlib import Path

import skia

from skeletal.font.gallery import PAGE, render_font_gallery

from .helpers import sanitize

ROOT = Path(__file__).parent.parent.parent
HANZI = ROOT / "tests" / "data" / "hanzi"


def _ink(path: Path) -> int:
    image = skia.Image.MakeFromEncoded(skia.Data.MakeWithCopy(path.read_bytes()))
    rgb = image.toarray(colorType=skia.kRGBA_8888_ColorType)[..., :3]
    return int((rgb.mean(axis=2) < 128).sum())


def test_font_gallery_builds_fonts_specimens_and_a_page(tmp_path):
    designs = tmp_path / "designs"
    designs.mkdir()
    for name in ("roman.json", "fig23_composite.json"):
        shutil.copy(ROOT / "examples" / "fonts" / name, designs)
    data = tmp_path / "hanzi"
    data.mkdir()
    for name in ("永.json", "字.json", "ARPHICPL.TXT"):
        shutil.copy(HANZI / name, data)
    out = tmp_path / "out"
    written = render_font_gallery(out, designs, cjk_data=data)
    assert written[-1] == out / PAGE and all(p.exists() for p in written)
    names = {p.name for p in written}
    assert {"roman.otf", "roman-variable.ttf", "roman.png", "roman-bold.png",
            "fig23_composite.otf", "fig23_composite.png", "SkeletalHanzi-sample.otf",
            "cjk.png", "ARPHICPL.TXT"} <= names
    for p in written:
        if p.suffix in (".otf", ".ttf"):
            sanitize(p, tmp_path)
    page = (out / PAGE).read_text(encoding="utf-8")
    faces = re.findall(r'@font-face \{ font-family: "([^"]+)"; src: url\("([^"]+)"\)', page)
    assert {f for _, f in faces} == {"roman-variable.ttf", "fig23_composite.otf",
                                     "SkeletalHanzi-sample.otf"}
    for family, _ in faces:
        assert f"font-family: {family}" in page  # every face is used
    assert "font-variation-settings: 'wght' 700" in page
    assert "永字" in page and "Arphic" in page
    regular, bold, cjk = (_ink(out / n) for n in ("roman.png", "roman-bold.png", "cjk.png"))
    assert regular > 1000 and bold > 1.2 * regular and cjk > 1000
