"""Higher-order strokes (DESIGN §2.7): the applications inside a definition's flesh.

An :class:`~skeletal.model.shapes.ApplicationShape` in a flesh names a stroke
of the definition's ``scope``; this module finds those strokes, checks that
they do not apply each other in a cycle and builds the nested
:class:`~skeletal.model.application.Application` objects. Evaluating them is
:func:`skeletal.deform.apply.flesh_picture`'s job; a stroke that applies itself
is drawn by the recursion renderer of the evaluation.
"""

from __future__ import annotations

from skeletal.deform.evaluation import Evaluation
from skeletal.errors import InputError
from skeletal.geometry.path_input import to_subpath
from skeletal.model.application import Application
from skeletal.model.shapes import ApplicationShape
from skeletal.model.stroke import Stroke


def applications(stroke: Stroke) -> list[ApplicationShape]:
    """The application shapes of ``stroke``'s flesh, in drawing order."""
    return [s for s in stroke.shapes if isinstance(s, ApplicationShape)]


def is_recursive(stroke: Stroke) -> bool:
    """Whether ``stroke``'s flesh applies ``stroke`` itself."""
    return any(target_stroke(stroke, s) is stroke for s in applications(stroke))


def self_applications(stroke: Stroke, tolerance: float) -> list[Application]:
    """The stroke's applications of itself, in flesh order (paths flattened to
    ``tolerance`` definition units where they are curved)."""
    return [nested_application(stroke, s, stroke, tolerance) for s in applications(stroke)
            if target_stroke(stroke, s) is stroke]


def target_stroke(stroke: Stroke, shape: ApplicationShape) -> Stroke:
    """The stroke that ``shape`` (in ``stroke``'s flesh) applies, from ``stroke.scope``."""
    target = stroke.scope.get(shape.stroke)
    if target is None:
        if shape.stroke == stroke.name:
            return stroke
        known = ", ".join(sorted(map(str, stroke.scope))) or "none"
        raise InputError(f"unknown stroke {shape.stroke!r} applied in the flesh of "
                         f"{label(stroke)} (known: {known})", "flesh")
    if not isinstance(target, Stroke):
        raise InputError(f"{shape.stroke!r} in the scope of {label(stroke)} is not a stroke",
                         "flesh")
    return target


def check_cycles(stroke: Stroke, evaluation: Evaluation | None = None) -> None:
    """Raise ``InputError`` if strokes reachable from ``stroke`` apply each other in a
    cycle (a → b → a); a stroke applying itself directly is recursion, not a cycle.
    A stroke found acyclic is remembered in ``evaluation``'s cache."""
    done = {} if evaluation is None else evaluation.cache.store("acyclic")  # used as a set
    if stroke in done:
        return
    visiting: set[int] = set()

    def visit(s: Stroke, stack: list[Stroke]) -> None:
        stack.append(s)
        visiting.add(id(s))
        for shape in applications(s):
            t = target_stroke(s, shape)
            if t is s or t in done:
                continue
            if id(t) in visiting:
                i = next(k for k, x in enumerate(stack) if x is t)
                names = [_name(x) for x in stack[i:]] + [_name(t)]
                raise InputError("strokes apply each other in a cycle: " + " → ".join(names),
                                 "flesh")
            visit(t, stack)
        stack.pop()
        visiting.discard(id(s))
        done[s] = True

    visit(stroke, [])


def nested_application(stroke: Stroke, shape: ApplicationShape, target: Stroke,
                       tolerance: float) -> Application:
    """The application ``shape`` of ``target`` inside ``stroke``'s flesh, its tolerance
    at most ``tolerance`` (definition units of ``stroke``)."""
    params = dict(shape.params)
    tol = min(float(tolerance), float(params.pop("tolerance", tolerance)))
    for key in ("start_tile", "end_tile", "corner_tile"):
        if isinstance(params.get(key), str):
            params[key] = target_stroke(stroke, ApplicationShape(params[key], shape.path))
    try:
        return Application(target, to_subpath(shape.path, "flesh/path"), tolerance=tol,
                           **params)
    except TypeError as e:
        raise InputError(f"bad application parameters in the flesh of {label(stroke)}: {e}",
                         "flesh") from None


def label(stroke: Stroke) -> str:
    """``"name"`` in quotes, or ``(unnamed)``: how messages name a stroke."""
    return f'"{stroke.name}"' if stroke.name else "(unnamed)"


def _name(stroke: Stroke) -> str:
    return stroke.name or "<unnamed>"
