"""Writing rendered frames: GIF, MP4, WebM, animated SVG or a folder of PNGs.

Every output is written atomically (:func:`skeletal.io.atomic.write_atomic`):
a file appears whole or not at all, also on Ctrl-C; a folder of frames gets
each ``frame_NNNNN.png`` whole. Video frames are the frames' PNGs decoded and
composited onto white (GIF and the video codecs keep no partial transparency);
MP4 (H.264) and WebM (VP9) use yuv420p, which needs even sizes, so a frame of
odd width or height gets one white column or row. GIF keeps delays in
hundredths of a second, so a frame's delay is ``1/fps`` rounded to that.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import numpy as np

from skeletal.animate.frames import FrameJob, frame_name, is_folder_output
from skeletal.animate.svg_animation import animated_svg
from skeletal.errors import InputError
from skeletal.io.atomic import write_atomic

VIDEO_CODECS = {".mp4": "libx264", ".webm": "libvpx-vp9"}
FORMATS = (".gif", ".svg") + tuple(VIDEO_CODECS)
#: Largest total of decoded pixels (bytes of RGB) kept in memory for one GIF.
MAX_GIF_BYTES = 1 << 30
#: Constant quality of H.264 / VP9 (lower is better; 18 is visually lossless for x264).
VIDEO_CRF = {".mp4": "18", ".webm": "24"}


def output_kind(output: str | os.PathLike) -> str:
    """``"dir"`` or one of :data:`FORMATS`; anything else raises ``InputError``."""
    if is_folder_output(output):
        return "dir"
    suffix = Path(output).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"expected an output ending in {', '.join(FORMATS)} or a folder "
                         f"(ending in /), got {suffix or 'no extension'}", "output")
    return suffix


def frame_format(kind: str) -> str:
    """The format each frame is rendered to for an output of ``kind``."""
    return ".svg" if kind == ".svg" else ".png"


def rgb_frame(png: bytes) -> np.ndarray:
    """A frame's PNG decoded to ``(h, w, 3)`` uint8, composited onto white."""
    import imageio.v3 as iio

    pixels = np.asarray(iio.imread(png, extension=".png"))
    if pixels.ndim == 2:
        pixels = np.repeat(pixels[:, :, None], 3, axis=2)
    if pixels.shape[2] == 4:
        alpha = pixels[:, :, 3:4].astype(np.float64) / 255.0
        rgb = pixels[:, :, :3].astype(np.float64) * alpha + 255.0 * (1.0 - alpha)
        return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)
    return pixels[:, :, :3]


def even(frame: np.ndarray) -> np.ndarray:
    """``frame`` with a white column/row added where its width/height is odd."""
    h, w = frame.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return frame
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), constant_values=255)


class Writer:
    """Collects frames in order (``add(job, data)``) and writes ``output`` on ``close()``."""

    def __init__(self, output: str | os.PathLike, fps: float, count: int):
        self.output, self.fps, self.count = output, fps, count
        self.kind = output_kind(output)
        self.frames: list = []
        self._video: Any = None  # an imageio plugin (untyped)
        if self.kind == "dir":
            Path(output).mkdir(parents=True, exist_ok=True)

    def add(self, job: FrameJob, data: bytes) -> None:
        if self.kind == "dir":
            write_atomic(Path(self.output) / frame_name(job.k), data)
        elif self.kind == ".svg":
            self.frames.append(data.decode("utf-8"))
        elif self.kind == ".gif":
            frame = rgb_frame(data)
            if frame.nbytes * self.count > MAX_GIF_BYTES:
                raise InputError(f"{self.count} frames of {frame.shape[1]}×{frame.shape[0]} "
                                 f"pixels are too many for a GIF (over {MAX_GIF_BYTES >> 20} MB "
                                 "in memory); write MP4/WebM or a folder of frames",
                                 "output")
            self.frames.append(frame)
        else:
            self._write_video(even(rgb_frame(data)))

    def _write_video(self, frame: np.ndarray) -> None:
        if self._video is None:
            import imageio.v3 as iio

            self._buffer = io.BytesIO()
            self._video = iio.imopen(self._buffer, "w", plugin="pyav", extension=self.kind)
            self._video.init_video_stream(VIDEO_CODECS[self.kind],
                                          fps=float(self.fps))
            stream = self._video._video_stream
            stream.options = {"crf": VIDEO_CRF[self.kind]}
            if self.kind == ".webm":
                stream.options = {**stream.options, "b": "0"}
        self._video.write_frame(frame)

    def close(self) -> None:
        """Write the output (nothing for a folder: its frames are already there)."""
        if self.kind == ".svg":
            write_atomic(self.output, animated_svg(self.frames, self.fps))
        elif self.kind == ".gif":
            write_atomic(self.output, gif_bytes(self.frames, self.fps))
        elif self.kind in VIDEO_CODECS and self._video is not None:
            self._video.close()
            write_atomic(self.output, self._buffer.getvalue())

    def abort(self) -> None:
        """Drop what was collected; nothing is written."""
        if self._video is not None:
            try:
                self._video.close()
            except Exception:  # noqa: BLE001 - the encoder's own failure is not the user's
                pass
        self.frames = []


def gif_bytes(frames: list[np.ndarray], fps: float) -> bytes:
    """An endlessly looping GIF of ``frames`` (RGB), each shown ``1/fps`` seconds."""
    import imageio.v3 as iio

    delay = max(10, int(round(100.0 / fps)) * 10)  # milliseconds, in whole hundredths
    return iio.imwrite("<bytes>", np.stack(frames), extension=".gif", duration=delay, loop=0)
