"""The order in which a Picture's shapes and layers are drawn, shared by every renderer.

Shapes are drawn in order; a shape whose ``style.layers`` differ from the
layers open so far closes the layers it is not in (innermost first) and
opens the ones it is in. Layers compare by identity, so two applications of
the same stroke draw two layers. Shapes whose ``style.role`` is ``"clip"``
or ``"mask"`` are not drawn in the walk: they are handed to the renderer
with the layer they clip or mask (their innermost layer), when it closes.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from skeletal.model.paint import Layer
from skeletal.model.picture import Picture


@dataclass
class Extras:
    """The clip and mask shapes (shape indices) of every layer, by ``id(layer)``."""

    clips: dict[int, list[int]] = field(default_factory=dict)
    masks: dict[int, list[int]] = field(default_factory=dict)

    def clip_of(self, layer: Layer) -> list[int]:
        return self.clips.get(id(layer), [])

    def mask_of(self, layer: Layer) -> list[int]:
        return self.masks.get(id(layer), [])


def extras(picture: Picture) -> Extras:
    """Clip and mask shapes of ``picture``'s layers."""
    out = Extras()
    for s, info in enumerate(picture.shapes):
        role, layers = info.style.role, info.style.layers
        if role == "paint" or not layers:
            continue
        table = out.clips if role == "clip" else out.masks
        table.setdefault(id(layers[-1]), []).append(s)
    return out


def walk(picture: Picture) -> Iterator[tuple[str, object]]:
    """``("open", layer)``, ``("shape", index)`` and ``("close", layer)`` events in order.

    Every opened layer is closed, the last ones at the end.
    """
    stack: list[Layer] = []
    for s, info in enumerate(picture.shapes):
        style = info.style
        if style.role != "paint":
            continue
        want = style.layers
        common = 0
        while common < min(len(stack), len(want)) and stack[common] is want[common]:
            common += 1
        while len(stack) > common:
            yield "close", stack.pop()
        for layer in want[common:]:
            stack.append(layer)
            yield "open", layer
        yield "shape", s
    while stack:
        yield "close", stack.pop()
