"""What an SVG import approximated or left out, grouped by kind.

Each kind of problem (an unsupported filter primitive, a font substitution,
a marker left out, …) is reported once, as one :class:`SVGImportWarning`
whose message names the file, the problem, how many elements have it and
the first few of them; the warning keeps every element's own line in
``lines`` (what ``--verbose`` prints).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

#: Elements named in a grouped warning's message (the rest are counted).
FIRST_ELEMENTS = 3


class SVGImportWarning(UserWarning):
    """Something in an SVG stroke definition was approximated or left out.

    ``lines`` holds one line per element (file, element, problem).
    """

    def __init__(self, message: str, lines: tuple[str, ...] = ()):
        super().__init__(message)
        self.lines = lines or (message,)


@dataclass
class _Kind:
    message: str
    elements: list[str] = field(default_factory=list)
    details: list[str] = field(default_factory=list)


@dataclass
class WarningLog:
    """Collects problems of one file; :meth:`emit` warns once per kind."""

    where: str
    kinds: dict[str, _Kind] = field(default_factory=dict)

    def add(self, kind: str, message: str, element: str, detail: str = "") -> None:
        """Note ``element`` (a label such as ``'path12'``) for the problem ``kind``.

        ``message`` describes the kind (the first one given is kept);
        ``detail`` is this element's own description (the message if empty).
        """
        entry = self.kinds.setdefault(kind, _Kind(message))
        if element in entry.elements:
            return
        entry.elements.append(element)
        entry.details.append(detail or message)

    def emit(self) -> None:
        for entry in self.kinds.values():
            n = len(entry.elements)
            first = ", ".join(entry.elements[:FIRST_ELEMENTS])
            more = f", … ({n - FIRST_ELEMENTS} more)" if n > FIRST_ELEMENTS else ""
            count = "1 element" if n == 1 else f"{n} elements"
            message = f"{self.where}: {entry.message} ({count}: {first}{more})"
            lines = tuple(f"{self.where}: element {el}: {d}"
                          for el, d in zip(entry.elements, entry.details, strict=True))
            warnings.warn(SVGImportWarning(message, lines), stacklevel=3)
        self.kinds.clear()
