"""Fuzz cases run in a child process with CPU, wall-clock and memory limits.

The in-process guard (:mod:`tests.fuzz.guard`) cannot stop a hang inside
compiled code (skia, pathops, numpy hold the interpreter; SIGALRM waits for
them) nor survive a segmentation fault. Here each case runs in a long-lived
worker process whose address space is capped with ``RLIMIT_AS``: the parent
sends one case at a time and waits for its outcome. A worker that dies (a
signal) is recorded as ``"crash"``; one that uses more than ``cpu`` seconds
of CPU time, or ``wall`` seconds of real time, on a case is killed and
recorded as ``"hang"``; either way a fresh worker takes the next case.
CPU time is the measure that matters on a loaded machine; the wall-clock
limit catches a worker blocked without using the CPU.

A case is a picklable tuple ``(name, args)``: ``name`` one of :data:`WORKS`.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import resource
import signal
import tempfile
import time
from pathlib import Path

#: Bytes of address space a worker may map (numpy, numba, skia and the case).
WORKER_MEMORY = 3 << 30
#: CPU seconds and wall-clock seconds one case may take before it counts as a hang.
CASE_CPU, CASE_WALL = 30.0, 240.0


def _png_document(data: bytes, fmt: str, tmp: Path, limit: str):
    from tests.fuzz.guard import render_document

    path = tmp / "image.png"
    path.write_bytes(data)
    doc = {"skeletal": 1, "canvas": {"width": 120, "height": 80},
           "strokes": {"s": {"backbone": [[0, 0], [100, 0]], "thickness": 40, "flesh": [
               {"type": "image", "href": str(path), "x": 0, "y": -20, "width": 100,
                "height": 40}]}},
           "items": [{"type": "application", "stroke": "s", "path": "M 10 40 Q 60 0 110 40",
                      "width": 30},
                     {"type": "image", "href": str(path), "x": 0, "y": 0, "width": 50,
                      "height": 30}]}
    return render_document(doc, fmt, limit=limit)


def _work(name: str, args: tuple, tmp: Path):
    """The callable of case ``(name, args)``, returning bytes."""
    from tests.fuzz import guard

    if name == "document":
        doc, fmt, base_dir = args
        return guard.render_document(doc, fmt, base_dir=base_dir)
    if name == "svg":
        (text,) = args
        return guard.render_svg_stroke(text, tmp, ".svg")
    if name == "png":
        data, fmt = args
        return _png_document(data, fmt, tmp, guard.CASE_LIMIT)
    if name == "test-crash":
        return lambda: os.abort()
    if name == "test-hang":
        return lambda: _spin()
    if name == "test-memory":
        return lambda: bytes(WORKER_MEMORY)
    raise ValueError(name)


def _spin():
    while True:
        pass


#: The kinds of case a worker runs.
WORKS = ("document", "svg", "png", "test-crash", "test-hang", "test-memory")


def _worker(conn, memory: int) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from tests.fuzz.guard import run_case

    with tempfile.TemporaryDirectory() as tmp:
        while True:
            try:
                case = conn.recv()
            except EOFError:
                return
            name, args, fmt = case
            try:
                work = _work(name, args, Path(tmp))
            except MemoryError:
                conn.send(("crash", "MemoryError while building the case"))
                continue
            conn.send(run_case(work, fmt, seconds=CASE_WALL + 60))


def _cpu_seconds(pid: int) -> float:
    """User plus system CPU time of process ``pid`` so far (Linux ``/proc``)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Runner:
    """Runs cases one after another in a worker process, replacing it when it dies or hangs."""

    def __init__(self, cpu: float = CASE_CPU, wall: float = CASE_WALL,
                 memory: int = WORKER_MEMORY):
        self.cpu, self.wall, self.memory = cpu, wall, memory
        self._ctx = mp.get_context("spawn")
        self._proc = None
        self._conn = None

    def _start(self) -> None:
        parent, child = self._ctx.Pipe()
        self._proc = self._ctx.Process(target=_worker, args=(child, self.memory), daemon=True)
        self._proc.start()
        child.close()
        self._conn = parent

    def _stop(self) -> None:
        if self._proc is not None:
            self._proc.kill()
            self._proc.join()
        self._proc = self._conn = None

    def run(self, name: str, args: tuple, fmt: str) -> tuple[str, str]:
        """``(outcome, detail)`` of one case (outcomes of :mod:`tests.fuzz.guard`)."""
        if self._proc is None or not self._proc.is_alive():
            self._start()
        assert self._proc is not None and self._conn is not None
        pid = self._proc.pid
        cpu0, t0 = _cpu_seconds(pid), time.monotonic()
        try:
            self._conn.send((name, args, fmt))
        except (BrokenPipeError, OSError):
            self._stop()
            return "crash", "the worker could not take the case"
        while True:
            try:
                if self._conn.poll(0.5):
                    return self._conn.recv()
            except (EOFError, OSError):
                pass
            if not self._proc.is_alive():
                code = self._proc.exitcode
                self._stop()
                what = (f"killed by {signal.Signals(-code).name}" if code and code < 0
                        else f"exit status {code}")
                return "crash", f"the worker died: {what}"
            used, waited = _cpu_seconds(pid) - cpu0, time.monotonic() - t0
            if used > self.cpu or waited > self.wall:
                self._stop()
                return "hang", f"{used:.0f} s of CPU, {waited:.0f} s of real time"

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
        self._stop()

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
