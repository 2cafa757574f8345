"""The parameters of one application of a stroke along a path (DESIGN §2.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from skeletal.defaults import (
    JOINT,
    METHOD,
    MITRE_LIMIT,
    STYLE,
    TOLERANCE,
    Joint,
    Method,
    StrokeStyle,
)
from skeletal.errors import InputError
from skeletal.geometry.path import Subpath
from skeletal.geometry.path_input import to_subpath
from skeletal.model.profile import Profile
from skeletal.model.stroke import Stroke

STYLES = StrokeStyle.names()
JOINTS = Joint.names()
METHODS = Method.names()


@dataclass(frozen=True, eq=False)
class Application:
    """``width`` (page units; ``None`` = the stroke's thickness), ``shear`` in degrees,
    ``tolerance`` the page-unit bound on flattening and refinement error;
    ``method="naive"`` replaces the bend by offsets along interpolated normals
    (for comparison only: it folds)."""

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

    def __post_init__(self):
        object.__setattr__(self, "path", to_subpath(self.path))
        object.__setattr__(self, "width_profile", Profile.of(self.width_profile, "width_profile"))
        object.__setattr__(self, "shear_profile", Profile.of(self.shear_profile, "shear_profile"))
        if self.width is not None:
            w = self.width
            if not isinstance(w, int | float) or not math.isfinite(w) or w == 0:
                raise InputError(f"width must be a non-zero finite number, got {w!r}", "width")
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
        if self.tolerance <= 0:
            raise InputError(f"tolerance must be positive, got {self.tolerance}", "tolerance")
        for name, kind in (("style", StrokeStyle), ("method", Method), ("joint", Joint)):
            object.__setattr__(self, name, kind.of(getattr(self, name), name))
        refs = tuple(tuple(map(float, rp)) for rp in self.reference_points)
        object.__setattr__(self, "reference_points", refs)
        _check_reference_points(refs)

    @property
    def nominal_width(self) -> float:
        return float(self.stroke.thickness if self.width is None else self.width)


def _check_reference_points(refs) -> None:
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
