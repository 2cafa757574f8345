"""``animate``: an animated document to GIF, MP4, WebM, animated SVG or PNG frames."""

from __future__ import annotations

import os

from skeletal.animate.cluster import render_frames
from skeletal.animate.frames import frame_jobs, load_animation
from skeletal.animate.progress import Progress
from skeletal.animate.writers import Writer, frame_format, output_kind
from skeletal.defaults import TOLERANCE


def animate(document, output: str | os.PathLike, *, fps: float | None = None,
            start: float | None = None, stop: float | None = None, scale: float = 1.0,
            tolerance: float = TOLERANCE, workers: int | None = None,
            scheduler: str | None = None, progress_stream=None) -> int:
    """Render every frame of ``document`` (a file name or dict with a ``timeline``) with
    ``start <= t < stop`` at ``fps`` (default the timeline's) to ``output``; the
    number of frames written.

    ``scale`` is pixels per page unit, ``tolerance`` the geometric error bound
    (page units); ``workers`` renders on a local Dask cluster of that many
    processes, ``scheduler`` on an existing cluster. A progress bar is drawn
    on ``progress_stream`` (default stderr) when it is a terminal. The output
    is written only when every frame is done (see :mod:`skeletal.animate.writers`).
    """
    kind = output_kind(output)
    animation = load_animation(document)
    fps = animation.timeline.fps if fps is None else fps
    jobs = frame_jobs(animation, fps=fps, start=start, stop=stop, fmt=frame_format(kind),
                      scale=scale, tolerance=tolerance)
    writer = Writer(output, fps, len(jobs))
    with Progress(len(jobs), stream=progress_stream) as bar:
        def on_frame(job, data):
            writer.add(job, data)
            bar.advance()

        try:
            render_frames(jobs, workers=workers, scheduler=scheduler, on_frame=on_frame)
        except BaseException:
            writer.abort()
            raise
    writer.close()
    return len(jobs)
