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

import numpy as np

from skeletal.model.paint import Layer
from skeletal.model.picture import Picture


@dataclass
class Extras:
    """The clip and mask shapes (shape indices) of every layer, by ``id(layer)``, and
    the bounds ``(xmin, ymin, xmax, ymax)`` of the vertices of all its shapes."""

    clips: dict[int, list[int]] = field(default_factory=dict)
    masks: dict[int, list[int]] = field(default_factory=dict)
    bounds: dict[int, np.ndarray] = field(default_factory=dict)

    def clip_of(self, layer: Layer) -> list[int]:
        return self.clips.get(id(layer), [])

    def mask_of(self, layer: Layer) -> list[int]:
        return self.masks.get(id(layer), [])


def extras(picture: Picture) -> Extras:
    """Clip and mask shapes and bounds of ``picture``'s layers."""
    out = Extras()
    if not any(info.style.layers for info in picture.shapes):
        return out
    v0 = picture.ring_offsets[picture.shape_offsets[:-1]]
    v1 = picture.ring_offsets[picture.shape_offsets[1:]]
    for s, info in enumerate(picture.shapes):
        role, layers = info.style.role, info.style.layers
        if not layers:
            continue
        xy = picture.coords[v0[s]:v1[s]]
        if len(xy):
            box = np.concatenate([xy.min(axis=0), xy.max(axis=0)])
            for layer in layers:
                old = out.bounds.get(id(layer))
                out.bounds[id(layer)] = box if old is None else np.concatenate(
                    [np.minimum(old[:2], box[:2]), np.maximum(old[2:], box[2:])])
        if role == "paint":
            continue
        table = out.clips if role == "clip" else out.masks
        table.setdefault(id(layers[-1]), []).append(s)
    return out


def walk(picture: Picture) -> Iterator[tuple[str, Layer | int]]:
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
