"""The parameters of one application of a stroke along a path (DESIGN §2.2)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from skeletal.defaults import (
    FLIP,
    JOINT,
    METHOD,
    MITRE_LIMIT,
    STYLE,
    TOLERANCE,
    BrushMode,
    Flip,
    Joint,
    Method,
    StrokeStyle,
)
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.geometry.path_input import to_subpath
from skeletal.limits import MAX_MAGNITUDE, MIN_SIZE, check_magnitude
from skeletal.model.colour import parse_colour
from skeletal.model.profile import Profile
from skeletal.model.stroke import Stroke

STYLES = StrokeStyle.names()
JOINTS = Joint.names()
METHODS = Method.names()
#: Largest fixed number of pieces per flesh edge.
MAX_SUBDIVISION = 4096
MODES = BrushMode.names()
FLIPS = Flip.names()


@dataclass(frozen=True, eq=False)
class Application:
    """``width`` (page units; ``None`` = the stroke's thickness), ``shear`` in degrees,
    ``tolerance`` the page-unit bound on flattening and refinement error;
    ``method="naive"`` replaces the bend by offsets along interpolated normals
    (for comparison only: it folds).

    Brush settings (DESIGN §8): ``mode`` ``"stretch"`` or ``"tile"`` (``None``: the
    stroke's own :attr:`~skeletal.model.stroke.Stroke.mode`); in tile mode
    ``spacing`` (``None``: copies stretched to fit; a number ≥ 0: copies keep their
    length and the least gap between them is ``spacing`` copy lengths, the rest of
    the path spread evenly over the gaps) and the optional ``start_tile``,
    ``end_tile`` and ``corner_tile`` strokes; ``flip`` mirrors the application
    (``"along"``, ``"across"``, ``"both"``); ``tint`` (a CSS colour) replaces every
    colour of the flesh by a tint of it by luminance.

    ``subdivision`` replaces adaptive refinement by equal pieces per flesh edge (see
    :func:`skeletal.deform.refine.fixed_cuts`; plus the partition cuts), so that strokes
    of the same topology give the same point structure (interpolatable masters)."""

    stroke: Stroke
    path: Subpath
    width: float | None = None
    shear: float = 0.0
    style: str = STYLE
    joint: str = JOINT
    mitre_limit: float = MITRE_LIMIT
    width_profile: Profile | None = None
    shear_profile: Profile | None = None
    reference_points: tuple[tuple[float, float], ...] = ()
    tolerance: float = TOLERANCE
    method: str = METHOD
    mode: str | None = None
    spacing: float | None = None
    start_tile: Stroke | None = None
    end_tile: Stroke | None = None
    corner_tile: Stroke | None = None
    flip: str = FLIP
    tint: str | None = None
    subdivision: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.stroke, Stroke):
            raise InputError(f"expected a Stroke, got {type(self.stroke).__name__}", "stroke")
        object.__setattr__(self, "path", to_subpath(self.path))
        object.__setattr__(self, "width_profile", Profile.of(self.width_profile, "width_profile"))
        object.__setattr__(self, "shear_profile", Profile.of(self.shear_profile, "shear_profile"))
        check_magnitude(np.concatenate([self.path.start[None], self.path.ctrl.reshape(-1, 2)]),
                        "path", "the path")
        if self.width is not None:
            w = self.width
            if not isinstance(w, int | float) or isinstance(w, bool) or not math.isfinite(w) \
                    or not MIN_SIZE <= abs(w) <= MAX_MAGNITUDE:
                raise InputError(f"width must be a non-zero number of magnitude from {MIN_SIZE:g} "
                                 f"to {MAX_MAGNITUDE:g}, got {w!r}", "width")
        for name in ("shear", "mitre_limit", "tolerance"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise InputError(f"expected a finite number, got {value!r}", name)
        if abs(self.shear) >= 90:
            raise InputError(f"shear must be strictly between -90 and 90 degrees, got {self.shear}",
                             "shear")
        if self.mitre_limit < 1:
            raise InputError(f"mitre_limit must be at least 1, got {self.mitre_limit}",
                             "mitre_limit")
        if not MIN_SIZE <= self.tolerance <= MAX_MAGNITUDE:
            raise InputError(f"tolerance must be a positive number from {MIN_SIZE:g} to "
                             f"{MAX_MAGNITUDE:g}, got {self.tolerance}", "tolerance")
        for name, kind in (("style", StrokeStyle), ("method", Method), ("joint", Joint)):
            object.__setattr__(self, name, kind.of(getattr(self, name), name))
        n = self.subdivision
        if n is not None and (not isinstance(n, int) or isinstance(n, bool)
                              or not 1 <= n <= MAX_SUBDIVISION):
            raise InputError(f"subdivision must be an integer from 1 to {MAX_SUBDIVISION}, "
                             f"got {n!r}", "subdivision")
        _check_brush(self)
        try:
            refs = tuple(tuple(map(float, rp)) for rp in self.reference_points)
        except (TypeError, ValueError):
            raise InputError("expected a list of [r, R] pairs", "reference_points") from None
        object.__setattr__(self, "reference_points", refs)
        _check_reference_points(refs)

    @property
    def nominal_width(self) -> float:
        return float(self.stroke.thickness if self.width is None else self.width)

    @property
    def brush_mode(self) -> str:
        """The mode in effect: ``mode``, else the stroke's own."""
        return self.stroke.mode if self.mode is None else self.mode


def _check_brush(app: Application) -> None:
    if app.mode is not None:
        object.__setattr__(app, "mode", BrushMode.of(app.mode, "mode"))
    object.__setattr__(app, "flip", Flip.of(app.flip, "flip"))
    if app.spacing is not None:
        sp = app.spacing
        if not isinstance(sp, int | float) or isinstance(sp, bool) or not math.isfinite(sp) \
                or sp < 0:
            raise InputError(f"spacing must be a number ≥ 0 (copy lengths), got {sp!r}",
                             "spacing")
    for name in ("start_tile", "end_tile", "corner_tile"):
        tile = getattr(app, name)
        if tile is not None and not isinstance(tile, Stroke):
            raise InputError(f"expected a Stroke, got {type(tile).__name__}", name)
    if app.tint is not None:
        try:
            parse_colour(app.tint)
        except (InputError, AttributeError, TypeError):
            raise InputError(f"tint must be a CSS colour, got {app.tint!r}", "tint") from None


def _check_reference_points(refs: Sequence[Sequence[float]]) -> None:
    prev_r = prev_R = 0.0
    for i, rp in enumerate(refs):
        where = f"reference_points/{i}"
        if len(rp) != 2 or not all(math.isfinite(v) for v in rp):
            raise InputError("expected [r, R] with finite numbers", where)
        r, R = rp
        if not (0 < r < 1 and 0 < R < 1):
            raise InputError(f"r and R must lie strictly between 0 and 1, got [{r}, {R}]", where)
        if r <= prev_r or R <= prev_R:
            raise InputError("reference points must be strictly increasing in r and R", where)
        prev_r, prev_R = r, R
