"""An attachment of one page application to a point of another (2-D models, DESIGN §7)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Attachment:
    """The child application's path follows a point of application ``parent`` (an index
    into the page items): the landing place of the anchor-origin ``anchor`` of the
    parent's stroke, or the point at arc-length fraction ``at`` of the parent's path.

    ``move == "path"`` translates the whole child path so that its start lies
    there; ``move == "start"`` moves only its first node (and keeps the first
    segment's start tangent).
    """

    parent: int
    anchor: str | None = None
    at: float | None = None
    move: str = "path"
