"""The built-in brush library: stroke definitions drawn as SVG (DESIGN §3.2).

Each ``NAME.svg`` in this folder is one stroke, used in documents as
``"library:NAME"`` and on the command line as ``skeletal apply library:NAME``.
Its ``<desc>`` (else its ``<title>``) is the one-line description that
``skeletal strokes`` lists. A stroke's backbone runs from ``(0, 50)`` to
``(400, 50)`` in its file (a tile-mode stroke, ``data-mode="tile"``, is one
shorter tile); its thickness line sets what ``width`` means (usually the
stroke's full width).
"""

from __future__ import annotations

from functools import cache, lru_cache
from pathlib import Path

from skeletal.errors import InputError
from skeletal.io.items import LIBRARY_PREFIX
from skeletal.model.stroke import Stroke
from skeletal.suggest import did_you_mean

SUFFIX = ".svg"
#: How documents and the command line name a library stroke: ``library:NAME``.
PREFIX = LIBRARY_PREFIX


def _folder():
    """The strokes' folder: this package's directory when installed as files (as pip
    installs it), else through ``importlib.resources`` (which imports zipfile, tempfile
    and more: a tenth of a small document's start-up)."""
    here = Path(__file__).parent
    if here.is_dir():
        return here
    from importlib import resources

    return resources.files(__name__)


@lru_cache(maxsize=1)
def _names() -> tuple[str, ...]:
    return tuple(sorted(entry.name[: -len(SUFFIX)] for entry in _folder().iterdir()
                        if entry.name.endswith(SUFFIX) and entry.is_file()))


def names() -> list[str]:
    """The names of the built-in strokes, sorted."""
    return list(_names())


def _check(name) -> str:
    if not isinstance(name, str) or name not in _names():
        known = ", ".join(_names())
        raise InputError(f"unknown library stroke {name!r}; known: {known}"
                         f"{did_you_mean(name, _names(), 'library:')}")
    return name


def _data(name: str) -> bytes:
    return _folder().joinpath(_check(name) + SUFFIX).read_bytes()


def _where(name: str) -> str:
    return f"library:{name}"


@cache
def _load(name: str) -> Stroke:
    from skeletal.io.svg_import import parse_svg_stroke  # svgelements: loaded on use

    return parse_svg_stroke(_data(name), _where(name), name=name)


def load(name: str, *, backbone=None, thickness: float | None = None) -> Stroke:
    """The built-in stroke ``name``; ``backbone``/``thickness`` override its own
    (in its file's units). Raises ``InputError`` for an unknown name."""
    if backbone is None and thickness is None:
        return _load(_check(name))
    from skeletal.io.svg_import import parse_svg_stroke

    return parse_svg_stroke(_data(name), _where(name), backbone=backbone, thickness=thickness,
                            name=name)


def describe(name: str) -> str:
    """One line about the stroke ``name``: its ``<desc>``, else its ``<title>``."""
    head, desc = _metadata(_check(name))
    return desc or head or name


@cache
def _metadata(name: str) -> tuple[str, str]:
    from skeletal.io.svg_xml import svg_metadata

    return svg_metadata(_data(name), _where(name))


def title(name: str) -> str:
    """The stroke's ``<title>`` (its name if it has none)."""
    return _metadata(_check(name))[0] or name


class _Resolver:
    """The library resolver that documents are parsed with: called with a name and a
    pointer it gives the stroke ``library:NAME`` (or plain ``NAME``), raising
    ``InputError`` at ``pointer``; like every resolver it may list the names it knows
    (documents offer them for unknown names)."""

    def __call__(self, name: str, pointer: str) -> Stroke:
        short = name[len(PREFIX):] if name.startswith(PREFIX) else name
        if short not in _names():
            raise InputError(f'unknown library stroke "{name}"; known: {", ".join(_names())}'
                             f"{did_you_mean(short, _names(), PREFIX)}", pointer)
        try:
            return load(short)
        except InputError as e:
            raise InputError(e.message if e.where is None else f"{e.where}: {e.message}",
                             pointer) from None

    @staticmethod
    def names() -> list[str]:
        return names()


resolve = _Resolver()
