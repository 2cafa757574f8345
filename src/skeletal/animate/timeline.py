"""The static document at time ``t`` of an animated one (DESIGN §7).

Every object holding ``"animate"`` (applications, anywhere; keyframes of
definitions) gets each animated parameter's value at ``t`` and loses its
``animate``; the document loses its ``timeline``. Values interpolate between
the keys around ``t``, shaped by the easing of the earlier key (its third
entry, else the track's ``"easing"``, else linear): numbers and lists of
numbers element by element, ``{"points": …}`` paths point by point, SVG path
data node by node (:func:`skeletal.geometry.tween.tween_path`). Before the
first key a track holds its first value, after the last key its last. The
input is never changed.
"""

from __future__ import annotations

import bisect

from skeletal.geometry.tween import tween_path
from skeletal.io.animated import ANIMATE_KEY, EASING_KEY, TIMELINE_KEY
from skeletal.model.easing import DEFAULT_EASING, ease


def document_at(data: dict, t: float) -> dict:
    """The static document (a new dict) that ``data`` shows at ``t`` seconds."""
    out = _at(data, t)
    out.pop(TIMELINE_KEY, None)
    return out


def _at(value, t: float):
    if isinstance(value, list):
        return [_at(v, t) for v in value]
    if not isinstance(value, dict):
        return value
    out = {k: _at(v, t) for k, v in value.items() if k != ANIMATE_KEY}
    tracks = value.get(ANIMATE_KEY)
    if isinstance(tracks, dict):
        default = tracks.get(EASING_KEY, DEFAULT_EASING)
        for param, track in tracks.items():
            if param != EASING_KEY:
                out[param] = value_at(track, t, default)
    return out


def value_at(track: list, t: float, easing=DEFAULT_EASING):
    """The value of ``track`` (``[[t, value(, easing)], ...]``, times increasing) at ``t``."""
    times = [key[0] for key in track]
    i = bisect.bisect_right(times, t) - 1
    if i < 0:
        return track[0][1]
    if i >= len(track) - 1:
        return track[-1][1]
    t0, t1 = times[i], times[i + 1]
    shape = track[i][2] if len(track[i]) > 2 else easing
    u = float(ease(shape, (t - t0) / (t1 - t0)))
    return mix(track[i][1], track[i + 1][1], u)


def mix(a, b, u: float):
    """``a`` (at ``u = 0``) and ``b`` (at ``u = 1``) mixed: numbers, lists, paths."""
    if u == 0.0:
        return a
    if u == 1.0:
        return b
    if isinstance(a, str):
        return tween_path(a, b, u)
    if isinstance(a, dict):
        return {**a, "points": mix(a["points"], b["points"], u)}
    if isinstance(a, list):
        return [mix(x, y, u) for x, y in zip(a, b, strict=True)]
    if isinstance(a, bool):
        return a
    return a + (b - a) * u
