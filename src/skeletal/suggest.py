"""“Did you mean …?” hints for unknown names, by :func:`difflib.get_close_matches`."""

from __future__ import annotations

from collections.abc import Iterable

#: Least similarity (difflib's ratio, 0..1) for a known name to be offered.
CUTOFF = 0.6


def close_matches(word: object, known: Iterable[str], n: int = 3) -> list[str]:
    """Up to ``n`` of ``known`` that look like ``word`` (best first; case ignored)."""
    if not isinstance(word, str) or not word:
        return []
    known = [k for k in known if isinstance(k, str)]
    lowered = {k.lower(): k for k in known}
    import difflib  # only once a name is unknown

    hits = difflib.get_close_matches(word.lower(), list(lowered), n=n, cutoff=CUTOFF)
    return [lowered[h] for h in hits]


def did_you_mean(word: object, known: Iterable[str], prefix: str = "") -> str:
    """``'; did you mean "x"?'`` (or ``"x" or "y"``) if ``word`` is close to a known name,
    else ``""``; to be appended to an error message. Hits are shown with ``prefix``."""
    hits = close_matches(word, known)
    if not hits:
        return ""
    return "; did you mean " + " or ".join(f'"{prefix}{h}"' for h in hits) + "?"
