"""Frozen data: styles, flesh shapes, pictures, stroke definitions, applications."""

from skeletal.model.application import Application
from skeletal.model.picture import Picture
from skeletal.model.profile import Profile
from skeletal.model.shapes import ImageShape, PathShape, PointsShape
from skeletal.model.stroke import Anchor, Stroke
from skeletal.model.style import Style

__all__ = [
    "Anchor",
    "Application",
    "ImageShape",
    "PathShape",
    "Picture",
    "PointsShape",
    "Profile",
    "Stroke",
    "Style",
]
