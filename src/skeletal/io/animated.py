"""Validation of time in documents (DESIGN §7): ``timeline``, ``animate`` tracks and
attachments of applications to each other, collected as JSON-pointer problems.

A track is ``[[t, value], ...]`` or ``[[t, value, easing], ...]``: times in
seconds, at least 0 and strictly increasing; each value checked as the static
parameter would be; an easing on a key shapes the change from that key to the
next (default: the track's ``"easing"`` entry of ``animate``, else linear).
Values of one track must interpolate: numbers; lists of pairs of one length;
paths of the same commands (node by node). Before the first key a track holds
the first value, after the last key the last; so the static document (what
``skeletal render`` draws) takes every track's first value: the frame at t = 0.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from skeletal.errors import InputError
from skeletal.geometry.tween import structure_difference
from skeletal.io.checks import (
    INVALID,
    Problem,
    Problems,
    child,
    choice,
    describe,
    finite,
    invalid,
    is_number,
    number,
    obj,
    positive,
    quoted,
    string,
)
from skeletal.model.easing import EASINGS
from skeletal.model.timeline import MAX_FRAMES, Timeline, frame_count

TIMELINE_KEY = "timeline"
ANIMATE_KEY = "animate"
EASING_KEY = "easing"
#: How an attached application follows: its whole path moves, or only its first node.
ATTACH_MOVES = ("path", "start")


def parse_timeline(p: Problems, value, pointer: str) -> Timeline | None:
    """``{"duration": s, "fps": n}`` (both positive; at most :data:`MAX_FRAMES` frames)."""
    if not obj(p, value, pointer, ("duration", "fps"), (), 'a timeline {"duration", "fps"}'):
        return None
    duration: Any = p.check(positive, value["duration"], child(pointer, "duration")) \
        if "duration" in value else INVALID
    fps: Any = p.check(positive, value["fps"], child(pointer, "fps")) if "fps" in value \
        else INVALID
    if invalid(duration, fps):
        return None
    if frame_count(duration, fps) > MAX_FRAMES:
        p.add(pointer, f"expected at most {MAX_FRAMES} frames, got "
                       f"{duration:g} s × {fps:g} fps")
        return None
    if frame_count(duration, fps) < 1:
        p.add(pointer, f"expected at least one frame, got {duration:g} s × {fps:g} fps")
        return None
    return Timeline(float(duration), float(fps))


def easing(value, pointer: str):
    """A name of :data:`EASINGS` or a cubic Bézier ``[x1, y1, x2, y2]`` with x1, x2 in [0, 1]."""
    if isinstance(value, str):
        return choice(value, pointer, EASINGS)
    if not isinstance(value, list) or len(value) != 4:
        raise Problem(pointer, f"expected one of {quoted(EASINGS)} or [x1, y1, x2, y2], "
                               f"got {describe(value)}")
    out = [finite(v, child(pointer, i)) for i, v in enumerate(value)]
    for i in (0, 2):
        number(out[i], child(pointer, i), "a number from 0 to 1", lambda v: 0 <= v <= 1)
    return tuple(out)


def parse_animate(p: Problems, value, pointer: str, checks: dict[str, Callable]) -> dict:
    """The first value (as given) of every valid track of ``animate``: the static
    document's values.

    ``checks[param](problems, value, pointer)`` checks one value of ``param``
    (returning :data:`INVALID` on failure); the keys of ``checks`` are the
    animatable parameters here.
    """
    if not obj(p, value, pointer, (), tuple(checks) + (EASING_KEY,),
               "an object of tracks by parameter"):
        return {}
    if EASING_KEY in value:
        p.check(easing, value[EASING_KEY], child(pointer, EASING_KEY))
    out = {}
    for param, track in value.items():
        if param in checks:
            first = _track(p, track, child(pointer, param), param, checks[param])
            if first is not INVALID:
                out[param] = track[0][1]
    if not out and len(value) == (EASING_KEY in value):
        p.add(pointer, "expected at least one track [[t, value], ...]")
    return out


def _track(p: Problems, value, pointer: str, param: str, check: Callable):
    if not isinstance(value, list) or not value:
        return p.add(pointer, f"expected a track [[t, value], ...] with at least one key, "
                              f"got {describe(value)}")
    before = len(p)
    values, last_t = [], None
    for k, key in enumerate(value):
        where = child(pointer, k)
        if not isinstance(key, list) or len(key) not in (2, 3):
            p.add(where, f"expected a key [t, value] or [t, value, easing], got {describe(key)}")
            continue
        t = p.check(number, key[0], child(where, 0), "a time in seconds ≥ 0",
                    lambda v: v >= 0)
        if t is not INVALID and last_t is not None and t <= last_t:
            p.add(child(where, 0), f"expected times in strictly increasing order, got {t:g} "
                                   f"after {last_t:g}")
        last_t = t if t is not INVALID else last_t
        if len(key) == 3:
            p.check(easing, key[2], child(where, 2))
        checked = check(p, key[1], child(where, 1))
        values.append((key[1], checked, child(where, 1)))
    if len(p) > before:
        return INVALID
    first = values[0][0]
    for raw, _, where in values[1:]:
        why = _difference(param, first, raw)
        if why is not None:
            p.add(where, why)
    return INVALID if len(p) > before else values[0][1]


def _difference(param: str, a, b) -> str | None:
    """Why values ``a`` and ``b`` (both valid) cannot be interpolated, or ``None``."""
    if is_number(a):
        return None
    if isinstance(a, str) or isinstance(b, str):
        if not (isinstance(a, str) and isinstance(b, str)):
            return "expected path data like the first key's (a path cannot change form)"
        try:
            return structure_difference(a, b)
        except InputError as e:
            return e.message
    if isinstance(a, dict):
        if not isinstance(b, dict):
            return 'expected {"points": …} like the first key\'s (a path cannot change form)'
        na, nb = len(a["points"]), len(b["points"])
        if na != nb:
            return f"expected {na} points as in the first key, got {nb}"
        if bool(a.get("smooth", False)) != bool(b.get("smooth", False)):
            return 'expected the same "smooth" as the first key'
        return None
    if len(a) != len(b):
        return f"expected {len(a)} pairs as in the first key, got {len(b)}"
    return None


def parse_attach(p: Problems, value, pointer: str) -> dict | None:
    """``{"to": ID, "anchor": NAME | "at": fraction, "move"?: "path" | "start"}``."""
    if not obj(p, value, pointer, ("to",), ("anchor", "at", "move"),
               'an attachment {"to": ID, "anchor": NAME} or {"to": ID, "at": fraction}'):
        return None
    before = len(p)
    out = {"to": p.check(string, value["to"], child(pointer, "to"), "an application id")
           if "to" in value else INVALID, "move": "path"}
    if ("anchor" in value) == ("at" in value):
        p.add(pointer, 'expected exactly one of "anchor" (an anchor-origin of the other '
                       'application\'s stroke) and "at" (a fraction of its path)')
    if "anchor" in value:
        out["anchor"] = p.check(string, value["anchor"], child(pointer, "anchor"),
                                "an anchor ID")
    if "at" in value:
        out["at"] = p.check(number, value["at"], child(pointer, "at"),
                            "a fraction from 0 to 1", lambda v: 0 <= v <= 1)
    if "move" in value:
        out["move"] = p.check(choice, value["move"], child(pointer, "move"), ATTACH_MOVES)
    return None if len(p) > before else out

