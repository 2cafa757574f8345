"""The design space of a design's masters (fontTools.designspaceLib), as fontmake reads it.

Axes are the design's (user and design coordinates alike, no axis map);
one source per master, the default first; one named instance per master at
its location, named by the master's style name, so that a variable font
built from it carries those instances in its ``fvar`` table.
"""

from __future__ import annotations

import re

from fontTools.designspaceLib import (
    AxisDescriptor,
    DesignSpaceDocument,
    InstanceDescriptor,
    SourceDescriptor,
)

from skeletal.font.design import FontDesign


def design_space(design: FontDesign, ufos: list | None = None,
                 filenames: list[str] | list[str | None] | None = None) -> DesignSpaceDocument:
    """The design space of ``design.masters``: sources carrying the master ``ufos``
    (in memory) and/or ``filenames`` (relative to the .designspace file), in the
    order of the masters."""
    count = len(design.masters)
    ufos = ufos if ufos is not None else [None] * count
    names: list[str | None] = list(filenames) if filenames is not None else [None] * count
    family = design.info["familyName"]
    doc = DesignSpaceDocument()
    for a in design.axes:
        doc.addAxis(AxisDescriptor(tag=a.tag, name=a.name, minimum=a.minimum,
                                   default=a.default, maximum=a.maximum))
    for m, ufo, filename in zip(design.masters, ufos, names, strict=True):
        location = {a.name: m.location[a.tag] for a in design.axes}
        doc.addSource(SourceDescriptor(font=ufo, filename=filename, name=m.name,
                                       familyName=family, styleName=m.style_name,
                                       location=location))
        doc.addInstance(InstanceDescriptor(
            name=f"{family} {m.style_name}", familyName=family, styleName=m.style_name,
            postScriptFontName=postscript_name(f"{family}-{m.style_name}"),
            location=location))
    return doc


def postscript_name(text: str) -> str:
    """``text`` without the characters a PostScript name may not hold (at most 63)."""
    return re.sub(r"[^!-~]|[\[\](){}<>/%]", "", text)[:63]


def master_filename(stem: str, master: str) -> str:
    """The UFO file name of a master beside ``stem``.designspace: ``STEM-MASTER.ufo``
    (characters other than letters, digits, ``.``, ``_`` and ``-`` become ``_``)."""
    return f"{stem}-{re.sub(r'[^A-Za-z0-9._-]', '_', master)}.ufo"
