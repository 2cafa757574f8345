"""Animation (DESIGN §7): documents over time rendered frame by frame.

:mod:`~skeletal.animate.timeline` turns an animated document into the static
document at time ``t``; :mod:`~skeletal.animate.frames` renders frames through
the public API, serially or on a Dask cluster
(:mod:`~skeletal.animate.cluster`); :mod:`~skeletal.animate.writers` writes
GIF, MP4, WebM, animated SVG (:mod:`~skeletal.animate.svg_animation`) or a
folder of numbered PNGs.
"""

from skeletal.animate.render import animate

__all__ = ["animate"]
