"""Skeletal strokes (Hsu, Lee & Wiseman 1993): vector pictures bent, stretched,
sheared and twisted along paths.

>>> import skeletal
>>> doc = skeletal.load("examples/joints.json")     # doctest: +SKIP
>>> skeletal.save(doc, "joints.svg")                # doctest: +SKIP
"""

from skeletal.api import Document, apply, load, load_stroke, picture, render_bytes, save
from skeletal.errors import SkeletalError
from skeletal.model.application import Application
from skeletal.model.picture import Picture
from skeletal.model.stroke import Stroke

__all__ = [
    "Application",
    "Document",
    "Picture",
    "SkeletalError",
    "Stroke",
    "apply",
    "load",
    "load_stroke",
    "picture",
    "render_bytes",
    "save",
]
