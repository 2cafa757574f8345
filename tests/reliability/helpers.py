"""Running the command line in a child process and classifying the outcome.

A case ends in one of: ``"ok"`` (exit 0, output written), ``"refused"``
(exit 2, one line ``skeletal: error: …`` on stderr, no output file) or a
failure class (``"crash"`` — a signal or another exit status —, ``"traceback"``,
``"hang"`` — past the CPU or wall-clock limit —, ``"bad refusal"``, ``"bad
output"``). Peak memory is read with ``resource.getrusage(RUSAGE_CHILDREN)``
in a fresh interpreter, so that each measurement is the child's own.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

_RUNNER = r"""
import json, resource, signal, subprocess, sys
argv, cpu, wall, memory = json.loads(sys.argv[1])
def limits():
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 5))
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
try:
    p = subprocess.run(argv, capture_output=True, timeout=wall, preexec_fn=limits)
    code = p.returncode
    out, err = p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")
    if code in (-signal.SIGXCPU, -signal.SIGKILL):
        code = None
except subprocess.TimeoutExpired:
    code, out, err = None, "", ""
peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
print(json.dumps({"code": code, "out": out, "err": err, "peak": peak}))
"""
#: Address space a child may map (bytes): past it, allocation fails inside the child.
CHILD_MEMORY = 4 << 30


@dataclass(frozen=True)
class Outcome:
    kind: str
    code: int | None
    err: str
    peak_bytes: int

    def __str__(self) -> str:
        return f"{self.kind} (exit {self.code}, {self.peak_bytes / 2**20:.0f} MB): {self.err[:400]}"


def env(no_jit: bool = False) -> dict:
    """This environment with the worktree's sources first; ``no_jit`` turns the compiled
    loops off (``SKELETAL_NO_JIT``)."""
    e = dict(os.environ)
    e["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + e.get("PYTHONPATH", "")
    if no_jit:
        e["SKELETAL_NO_JIT"] = "1"
    return e


def run_cli(args: list, output: Path | None = None, timeout: float = 60.0,
            wall: float | None = None, no_jit: bool = False) -> Outcome:
    """``skeletal ARGS`` in a child process, classified; ``output`` is the file it writes.

    The child may use ``timeout`` seconds of CPU time (on a loaded machine, wall-clock
    time says little) and ``wall`` seconds of real time (default four times ``timeout``;
    a child blocked on a FIFO uses no CPU), and map at most :data:`CHILD_MEMORY`; past
    either limit the case is a ``"hang"``. ``no_jit`` runs it without the compiled loops.
    """
    argv = [sys.executable, "-m", "skeletal", *map(str, args)]
    wall = 4 * timeout if wall is None else wall
    spec = json.dumps([argv, int(timeout), wall, CHILD_MEMORY])
    p = subprocess.run([sys.executable, "-c", _RUNNER, spec],
                       capture_output=True, text=True, env=env(no_jit), timeout=wall + 30)
    r = json.loads(p.stdout)
    return Outcome(classify(r["code"], r["err"], output), r["code"], r["err"], r["peak"])


def classify(code: int | None, err: str, output: Path | None) -> str:
    if code is None:
        return "hang"
    if "Traceback" in err:
        return "traceback"
    if code == 0:
        if output is not None and not output.is_file():
            return "bad output"
        return "ok"
    if code == 2:
        lines = err.splitlines()
        if len(lines) == 1 and lines[0].startswith("skeletal: error: ") and (
                output is None or not output.exists()):
            return "refused"
        return "bad refusal"
    return "crash"


def write_doc(path: Path, doc: dict) -> Path:
    path.write_text(json.dumps(doc))
    return path


def example(name: str) -> dict:
    return json.loads((EXAMPLES / name).read_text())
