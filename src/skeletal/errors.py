"""The error hierarchy: every problem a user can cause is a ``SkeletalError``.

Messages say where the problem is (file, JSON pointer, SVG element id) and what
was expected; the CLI prints ``str(error)`` and exits with status 2.
"""

from __future__ import annotations


class SkeletalError(Exception):
    """Root of every error raised on bad input or impossible geometry."""


class InputError(SkeletalError):
    """A value given by the user is not what was expected.

    ``where`` names the place (a JSON pointer such as ``/items/3/width``, an SVG
    element id, or a parameter name); it is prefixed to the message.
    """

    def __init__(self, message: str, where: str | None = None):
        self.where = where
        self.message = message
        super().__init__(f"{where}: {message}" if where else message)


class PathDataError(InputError):
    """SVG path data that cannot be parsed; ``position`` is the character index, if known."""

    position: int | None = None


class GeometryError(InputError):
    """Geometry that admits no result: zero-length backbone, one-point path, …"""


class ValidationError(InputError):
    """A document with one or more problems, all collected before raising.

    ``problems`` is a list of ``(pointer, message)`` pairs.
    """

    def __init__(self, problems: list[tuple[str, str]], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        lines = [f"{p or '/'}: {m}" for p, m in self.problems]
        head = f"{source}: " if source else ""
        count = len(lines)
        summary = f"{head}{count} problem{'s' if count != 1 else ''} in document"
        InputError.__init__(self, summary + "\n  " + "\n  ".join(lines))
        self.where = source


class RecursionLimitError(InputError):
    """A recursive or higher-order stroke whose expansion is unbounded or too large."""


class LimitError(InputError):
    """Work past the document's budget or a number past the magnitude bound (DESIGN §9);
    the message says what the work needs and how to raise the budget."""


class InputFileError(InputError, OSError):
    """An input file that cannot be read, is not a regular file or is too large; ``where``
    is the file name. Also an ``OSError``, for callers that catch those."""
def error_line(error: BaseException) -> str:
    """One line that says what went wrong."""
    if isinstance(error, ValidationError):
        head = f"{error.source}: " if error.source else ""
        problems = [f"{p or '/'}: {m}" for p, m in error.problems]
        if len(problems) > 1:
            head += f"{len(problems)} problems: "
        return head + "; ".join(problems)
    if isinstance(error, OSError) and error.filename is not None:
        return f"{error.filename}: {error.strerror or error}"
    return " ".join(str(error).split())
