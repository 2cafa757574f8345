"""Recursive strokes (DESIGN §2.7): a stroke whose flesh applies itself.

Its ``recursion`` setting picks the renderer: ``ifs`` (random iteration,
:mod:`skeletal.recursive.ifs`) or ``expand`` (deterministic recursion with a
condensation set, :mod:`skeletal.recursive.expand`). Either produces the
flesh in definition coordinates; ``apply`` then bends it like any flesh.
"""

from __future__ import annotations

from skeletal.defaults import RecursionMode
from skeletal.deform.evaluation import Evaluation, evaluation_or_new
from skeletal.errors import InputError
from skeletal.model.picture import Picture
from skeletal.model.stroke import Stroke
from skeletal.recursive.expand import expand_picture
from skeletal.recursive.ifs import chaos_game, ifs_picture, parametric_maps, straight_application

MODES = RecursionMode.names()


def evaluation() -> Evaluation:
    """A fresh evaluation that draws recursive strokes with :func:`recursive_flesh`."""
    return Evaluation(recursion=recursive_flesh)


def recursive_flesh(stroke: Stroke, tolerance: float,
                    evaluation: Evaluation | None = None) -> Picture:
    """The flesh of a recursive stroke (definition coordinates, within ``tolerance``
    definition units), drawn by the mode of ``stroke.recursion``; results are
    memoised in ``evaluation``'s cache. This is the ``recursion`` renderer of
    :func:`evaluation`."""
    evaluation = evaluation_or_new(evaluation)
    mode = (stroke.recursion or {}).get("mode")
    if mode == "ifs":
        return ifs_picture(stroke, tolerance, evaluation)
    if mode == "expand":
        return evaluation.cache.get("expand", (stroke, float(tolerance)),
                                    lambda: expand_picture(stroke, tolerance, evaluation))
    raise InputError(f"recursion mode must be one of {', '.join(MODES)}, got {mode!r}",
                     "recursion/mode")


__all__ = [
    "chaos_game",
    "evaluation",
    "expand_picture",
    "ifs_picture",
    "parametric_maps",
    "recursive_flesh",
    "straight_application",
]
