"""Images for ``image`` items: files or ``data:`` URLs, decoded completely or refused."""

from __future__ import annotations

import base64
import binascii
import urllib.parse
from pathlib import Path

import numpy as np

from skeletal.io.checks import Problem

#: Largest decoded image accepted (pixels).
MAX_IMAGE_PIXELS = 64_000_000


def load_image(href: str, base_dir: Path | None, pointer: str) -> np.ndarray:
    """RGBA ``uint8`` ``(h, w, 4)`` pixels of a PNG/JPEG/… file or ``data:`` URL."""
    if href.startswith("data:"):
        header, comma, payload = href.partition(",")
        if not comma:
            raise Problem(pointer, "expected a data: URL with a comma before the data")
        try:
            if header.endswith(";base64"):
                data = base64.b64decode(payload, validate=True)
            else:
                data = urllib.parse.unquote_to_bytes(payload)
        except (binascii.Error, ValueError):
            raise Problem(pointer, "expected base64 data in the data: URL") from None
        name = "data: URL"
    else:
        path = Path(href) if base_dir is None else Path(base_dir) / href
        try:
            data = path.read_bytes()
        except OSError as e:
            raise Problem(pointer, f'cannot read image file "{path}": {e.strerror}') from None
        name = f'"{path}"'
    import skia  # on first use: most documents have no images, and skia takes long to load

    encoded = skia.Data.MakeWithCopy(data)  # must outlive the codec, which reads it lazily
    try:
        codec = skia.Codec.MakeFromData(encoded) if data else None
    except RuntimeError:  # skia-python raises instead of returning null
        codec = None
    if codec is None:
        raise Problem(pointer, f"expected an image (PNG, JPEG, WebP, GIF), cannot decode {name}")
    w, h = codec.getInfo().width(), codec.getInfo().height()
    if w * h > MAX_IMAGE_PIXELS:
        raise Problem(pointer, f"expected an image of at most {MAX_IMAGE_PIXELS:,} pixels, "
                               f"{name} has {w}×{h}")
    info = skia.ImageInfo.Make(w, h, skia.kRGBA_8888_ColorType, skia.kUnpremul_AlphaType)
    pixels = np.zeros((h, w, 4), np.uint8)
    result = codec.getPixels(info, pixels, 4 * w)
    if result != skia.Codec.Result.kSuccess:
        # a truncated file decodes partly (missing rows transparent): refuse it
        raise Problem(pointer, f"expected a complete image, {name} is damaged or cut short "
                               f"({str(result).rsplit('.', 1)[-1]})")
    pixels.setflags(write=False)
    return pixels
