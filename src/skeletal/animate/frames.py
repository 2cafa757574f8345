"""Frames of an animated document, each rendered through the public API.

Frame ``k`` is the static document at ``t = k / fps``
(:func:`~skeletal.animate.timeline.document_at`) loaded and rendered like any
document, so every feature of documents animates. A :class:`FrameJob` holds
everything one frame needs and is rendered by :func:`render_frame` — the same
function serially and on Dask workers, so the bytes are the same.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from skeletal.animate.timeline import document_at
from skeletal.api import load, read_json, render_bytes
from skeletal.defaults import TOLERANCE
from skeletal.errors import InputError, ValidationError
from skeletal.io.document import Document
from skeletal.model.timeline import Timeline


@dataclass(frozen=True)
class Animation:
    """A checked animated document: its JSON ``data``, the folder its relative file
    names are read from, its file name (for messages) and its ``timeline``."""

    data: dict
    base_dir: str | None
    source: str | None
    timeline: Timeline
    canvas: dict


@dataclass(frozen=True)
class FrameJob:
    """One frame to render: frame number ``k`` at ``t`` seconds, output ``fmt``
    (``.png`` or ``.svg``), PNG ``scale`` and ``tolerance`` (page units)."""

    animation: Animation | None  # None only while the job travels to a worker without it
    k: int
    t: float
    fmt: str = ".png"
    scale: float = 1.0
    tolerance: float = TOLERANCE


def load_animation(source) -> Animation:
    """An :class:`Animation` from a document file name (or dict) with a ``timeline``.

    The whole document, tracks included, is checked first (``ValidationError``
    listing every problem); a document without a timeline is refused.
    """
    if isinstance(source, dict):
        data, base, name = source, None, None
    else:
        path = Path(source)
        data, base, name = read_json(path), str(path.parent), str(path)
    document = load(data, base_dir=base, name=name)
    if document.timeline is None:
        raise InputError('expected a document with a "timeline": {"duration": seconds, '
                         '"fps": n} (DESIGN §7)', f"{name}: /" if name else "/")
    return Animation(data, base, name, document.timeline, dict(document.canvas))


def document_at_time(animation: Animation, t: float) -> Document:
    """The checked static document of ``animation`` at ``t`` seconds.

    Problems that only arise at ``t`` (e.g. interpolated reference points out
    of order) are reported with the time in the file name part.
    """
    where = f"{animation.source or 'document'} at t = {t:g} s"
    try:
        return load(document_at(animation.data, t), base_dir=animation.base_dir, name=where)
    except ValidationError:
        raise
    except InputError as e:
        raise InputError(e.message, f"{where}: {e.where}" if e.where else where) from None


def render_frame(job: FrameJob) -> bytes:
    """The bytes of one frame (``job.fmt``), as :func:`skeletal.api.render_bytes` makes them."""
    assert job.animation is not None  # workers put the animation back (see cluster)
    document = document_at_time(job.animation, job.t)
    return render_bytes(document, job.fmt, tolerance=job.tolerance, scale=job.scale)


def frame_jobs(animation: Animation, *, fps: float | None = None, start: float | None = None,
               stop: float | None = None, fmt: str = ".png", scale: float = 1.0,
               tolerance: float = TOLERANCE) -> list[FrameJob]:
    """A job for every frame at ``fps`` (default the timeline's) with ``start <= t < stop``."""
    try:
        frames = animation.timeline.frames(fps, start, stop)
    except ValueError as e:
        raise InputError(str(e), "--fps") from None
    if not frames:
        raise InputError(f"expected at least one frame between --from and --to within the "
                         f"timeline (0 to {animation.timeline.duration:g} s)", "--from/--to")
    return [FrameJob(animation, k, t, fmt, scale, tolerance) for k, t in frames]


def frame_name(k: int) -> str:
    """The file name of frame ``k`` in a folder of frames: ``frame_00042.png``."""
    return f"frame_{k:05d}.png"


def is_folder_output(output: str | os.PathLike) -> bool:
    """Whether ``output`` names a folder of frames (ends in a separator or is a folder)."""
    text = os.fspath(output)
    return text.endswith(("/", os.sep)) or Path(text).is_dir()
