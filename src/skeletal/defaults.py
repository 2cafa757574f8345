"""Every default and every named choice of skeletal, in one place (DESIGN §4.4).

Choices are string enums: members compare equal to their plain strings
(``Joint.MITRE == "mitre"``), so documents, command lines and code may pass
either. :meth:`Choice.of` checks a value and returns the member; it accepts
the aliases listed in ``_aliases`` (the SVG spelling ``"miter"`` for the
joint ``"mitre"``). Lengths are page units unless stated.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Self

from skeletal.errors import InputError
from skeletal.suggest import did_you_mean

#: Largest geometric error (page units) of flattening, bending, refinement and curve fitting.
TOLERANCE = 0.05
#: Longest mitre, in stroke widths (SVG's ``stroke-miterlimit``), before a corner is bevelled.
MITRE_LIMIT = 4.0
#: PNG pixels / PDF points per page unit.
SCALE = 1.0


class Choice(StrEnum):
    """A named choice; subclasses list the allowed values."""

    @classmethod
    def _aliases(cls) -> dict[str, str]:
        return {}

    @classmethod
    def _missing_(cls, value: object) -> Choice | None:
        alias = cls._aliases().get(value) if isinstance(value, str) else None
        return None if alias is None else cls(alias)

    @classmethod
    def of(cls, value: object, where: str | None = None) -> Self:
        """``value`` as a member; raises ``InputError`` at ``where`` listing the choices."""
        try:
            return cls(value)  # type: ignore[arg-type]  # anything may arrive; ValueError
        except ValueError:
            raise InputError(f"expected one of {', '.join(cls.names())}, got {value!r}"
                             f"{did_you_mean(value, cls.names())}", where) from None

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The allowed values (aliases not included)."""
        return tuple(m.value for m in cls)

    @classmethod
    def accepted(cls) -> tuple[str, ...]:
        """The allowed values followed by their aliases."""
        return cls.names() + tuple(cls._aliases())


class Joint(Choice):
    """How a bent stroke (or a stroked outline) turns a corner of its path."""

    MITRE = "mitre"
    BEVEL = "bevel"
    ROUND = "round"

    @classmethod
    def _aliases(cls) -> dict[str, str]:
        return {"miter": "mitre"}

    @property
    def svg(self) -> str:
        """The SVG ``stroke-linejoin`` spelling."""
        return "miter" if self is Joint.MITRE else self.value


class Cap(Choice):
    """The end of an open stroked line (SVG ``stroke-linecap``)."""

    BUTT = "butt"
    ROUND = "round"
    SQUARE = "square"


class StrokeStyle(Choice):
    """``sausage``: widths and shears follow the path normal; ``ribbon``: they keep
    their page direction at the start (the paper's ribbon strokes)."""

    SAUSAGE = "sausage"
    RIBBON = "ribbon"


class Method(Choice):
    """``skeletal``: the paper's deformation model; ``naive``: offsets along interpolated
    normals (the paper's Fig. 9b), kept to show what the model avoids."""

    SKELETAL = "skeletal"
    NAIVE = "naive"


class FillRule(Choice):
    NONZERO = "nonzero"
    EVENODD = "evenodd"


class StrokeMode(Choice):
    """``outline``: a stroked shape becomes its filled outline before deformation;
    ``hairline``: it keeps a line of constant on-page width."""

    OUTLINE = "outline"
    HAIRLINE = "hairline"


class RecursionMode(Choice):
    """How a stroke that applies itself is drawn (DESIGN §2.7)."""

    IFS = "ifs"
    EXPAND = "expand"


class BrushMode(Choice):
    """``stretch``: one copy of the flesh spans the path (the paper); ``tile``: copies at
    the stroke's own aspect laid end to end, like a pattern brush (DESIGN §8)."""

    STRETCH = "stretch"
    TILE = "tile"


class Flip(Choice):
    """Mirror images of an application in its straight frame (DESIGN §8): ``along`` the
    path, ``across`` it, or ``both`` (a half turn: the reversed path)."""

    NONE = "none"
    ALONG = "along"
    ACROSS = "across"
    BOTH = "both"


JOINT = Joint.MITRE
CAP = Cap.BUTT
STYLE = StrokeStyle.SAUSAGE
METHOD = Method.SKELETAL
FILL_RULE = FillRule.NONZERO
STROKE_MODE = StrokeMode.OUTLINE
MODE = BrushMode.STRETCH
FLIP = Flip.NONE
