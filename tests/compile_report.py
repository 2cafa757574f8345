"""A record of numba's compiles during a test run, switched on by ``SKELETAL_COMPILE_REPORT``.

Set the variable to a file name (``SKELETAL_COMPILE_REPORT=compiles.txt pytest``; add
``NUMBA_CACHE_DIR=$(mktemp -d)`` for a cold run) and the session ends by writing, per
compiled function, how many signatures it was compiled for and the seconds its compiles
took (wall, own time: the compiles of the functions it calls are counted for them), then
the seconds per module and the tests that paid for the most compiling. In a parallel run
each worker writes its own file, named with the worker's id (``compiles.gw0.txt``). numba broadcasts
the ``numba:compile`` event only for a compile, never for a load from its on-disk cache.
"""

from __future__ import annotations

import os
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

VARIABLE = "SKELETAL_COMPILE_REPORT"


class CompileRecorder:
    """Own and total compile seconds per dispatcher and per test (nested compiles subtracted)."""

    def __init__(self):
        self.own = Counter()
        self.total = Counter()
        self.count = Counter()
        self.signatures = defaultdict(list)
        self.by_test = Counter()
        self.test = "(collection)"
        self._stack = []

    def install(self):
        from numba.core import event

        recorder = self

        class Listener(event.Listener):
            def on_start(self, ev):
                recorder._stack.append([time.perf_counter(), 0.0])

            def on_end(self, ev):
                start, nested = recorder._stack.pop()
                spent = time.perf_counter() - start
                dispatcher = ev.data["dispatcher"]
                key = f"{dispatcher.py_func.__module__}.{dispatcher.py_func.__qualname__}"
                self_time = spent - nested
                recorder.own[key] += self_time
                recorder.total[key] += spent
                recorder.count[key] += 1
                recorder.signatures[key].append(str(ev.data["args"]))
                recorder.by_test[recorder.test] += self_time
                if recorder._stack:
                    recorder._stack[-1][1] += spent

        event.register("numba:compile", Listener())

    def write(self, path: Path):
        modules = Counter()
        for key, seconds in self.own.items():
            modules[key.rsplit(".", 1)[0]] += seconds
        lines = [f"compile seconds (own) {sum(self.own.values()):.1f} "
                 f"in {sum(self.count.values())} compiles", "", "per module:"]
        lines += [f"  {seconds:7.1f} s  {name}" for name, seconds in modules.most_common()]
        lines += ["", "per function: own s, with callees s, signatures"]
        for key, seconds in self.own.most_common():
            lines.append(f"  {seconds:7.1f} {self.total[key]:7.1f} {self.count[key]:3d}  {key}")
            lines += [f"        {sig}" for sig in self.signatures[key]]
        lines += ["", "signatures at the end (compiled or loaded from the cache), per function:"]
        lines += [f"  {len(sigs):3d}  {name}" for name, sigs in loaded_signatures()]
        lines += ["", "tests that compiled most (own s):"]
        lines += [f"  {seconds:7.1f} s  {name}" for name, seconds in self.by_test.most_common(40)]
        path.write_text("\n".join(lines) + "\n")


def loaded_signatures():
    """``(name, signatures)`` of every compiled function of the loaded skeletal modules."""
    from numba.core.dispatcher import Dispatcher

    found = {}
    for name, module in list(sys.modules.items()):
        if not name.startswith("skeletal."):
            continue
        for value in list(vars(module).values()):
            if isinstance(value, Dispatcher):
                key = f"{value.py_func.__module__}.{value.py_func.__qualname__}"
                found[key] = value.signatures
    return sorted(found.items(), key=lambda item: (-len(item[1]), item[0]))


RECORDER: CompileRecorder | None = None


def start():
    """Install the recorder when the variable asks for it (and numba is installed)."""
    global RECORDER
    if not os.environ.get(VARIABLE):
        return
    try:
        import numba  # noqa: F401
    except ImportError:
        print("compile report: numba is not installed", file=sys.stderr)
        return
    RECORDER = CompileRecorder()
    RECORDER.install()


def current_test(nodeid: str):
    if RECORDER is not None:
        RECORDER.test = nodeid


def finish():
    """Write the report; each worker of a parallel run (pytest-xdist) to its own file."""
    if RECORDER is not None:
        path = Path(os.environ[VARIABLE])
        worker = os.environ.get("PYTEST_XDIST_WORKER")
        RECORDER.write(path.with_name(f"{path.stem}.{worker}{path.suffix}") if worker else path)
