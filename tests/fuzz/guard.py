"""Running one fuzz case in-process and classifying its outcome.

Outcome classes: ``"valid"`` (the output checks out: SVG parses as XML with
only finite numbers, geometry JSON parses without NaN, PNG/PDF bytes carry
their signature), ``"refused"`` (a :class:`~skeletal.errors.SkeletalError`
whose one-line message names the place); failures: ``"crash"`` (any other
exception), ``"hang"`` (past the time limit), ``"warning"`` (a numpy
RuntimeWarning reached the caller), ``"bad output"``, ``"bad refusal"``.
"""

from __future__ import annotations

import contextlib
import json
import re
import signal
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import skeletal
from skeletal.api import render_bytes
from skeletal.errors import SkeletalError

FAILURES = ("crash", "hang", "warning", "bad output", "bad refusal")
#: Work budget of one fuzz case: small, so that every case is quick.
CASE_LIMIT = "48M"
#: Seconds one case may take before it counts as a hang.
CASE_SECONDS = 30.0


class _Hang(BaseException):
    pass


@contextlib.contextmanager
def _deadline(seconds: float):
    def alarm(signum, frame):
        raise _Hang

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def run_case(work: Callable[[], bytes], fmt: str, seconds: float = CASE_SECONDS
             ) -> tuple[str, str]:
    """``(outcome, detail)`` of ``work()``, which returns the bytes of format ``fmt``."""
    try:
        with warnings.catch_warnings(record=True) as caught, _deadline(seconds):
            warnings.simplefilter("always")
            data = work()
    except _Hang:
        return "hang", f"over {seconds:g} s"
    except SkeletalError as e:
        line = " ".join(str(e).split())
        return ("refused", line) if line and ":" in line else ("bad refusal", repr(e))
    except Exception as e:  # noqa: BLE001 - classifying is the point
        return "crash", f"{type(e).__name__}: {e}"[:500]
    numpy_warnings = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    if numpy_warnings:
        return "warning", str(numpy_warnings[0].message)
    problem = output_problem(data, fmt)
    return ("bad output", problem) if problem else ("valid", "")


_NUMBER = re.compile(r"\b(?:nan|inf|infinity)\b", re.IGNORECASE)


def output_problem(data: bytes, fmt: str) -> str | None:
    """What is wrong with rendered bytes, or ``None``."""
    if fmt == ".svg":
        try:
            root = ET.fromstring(data)
        except ET.ParseError as e:
            return f"SVG is not XML: {e}"
        for el in root.iter():
            for key, value in el.attrib.items():
                if key != "id" and _NUMBER.search(value):
                    return f"non-finite number in SVG attribute {key}={value[:60]!r}"
        return None
    if fmt == ".json":
        try:
            json.loads(data, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
        except ValueError as e:
            return f"geometry JSON invalid: {e}"
        return None
    signature = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF"}[fmt]
    return None if data.startswith(signature) else f"{fmt} bytes lack their signature"


def render_document(doc, fmt: str = ".svg", base_dir: Path | None = None,
                    limit: str = CASE_LIMIT) -> Callable[[], bytes]:
    """The work of rendering a document (a dict) through the API."""
    def work() -> bytes:
        loaded = skeletal.load(doc, base_dir=base_dir, name="fuzz.json", limit=limit)
        return render_bytes(loaded, fmt, limit=limit)
    return work


def render_svg_stroke(text: str, tmp: Path, fmt: str = ".svg",
                      limit: str = CASE_LIMIT) -> Callable[[], bytes]:
    """The work of applying an SVG stroke definition along a curve."""
    def work() -> bytes:
        path = tmp / "stroke.svg"
        path.write_text(text, encoding="utf-8")
        stroke = skeletal.load_stroke(path)
        app = skeletal.Application(stroke, "M 10 50 C 60 0 120 100 190 50", width=20)
        picture = skeletal.apply(app)
        return render_bytes(picture, fmt, limit=limit)
    return work
