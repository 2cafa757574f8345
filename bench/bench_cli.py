"""Command-line start-to-finish benchmark: ``skeletal render`` of a small document.

Renders ``examples/joints.json`` to SVG in a fresh process, beside two
baselines from the same run: an empty Python process and one that only
imports numpy. Wall times and CPU times (user + system, less sensitive to
other load on the machine) are the best of five runs. Bytecode caching is
allowed (``PYTHONDONTWRITEBYTECODE`` dropped, one warm-up run), as in an
installed package.

Run as ``python bench/bench_cli.py``.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def wall(args, repeats=5) -> tuple[float, float]:
    """Best wall time and best CPU time (user + system) of ``args`` in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    subprocess.run(args, check=True, env=env, capture_output=True)  # writes bytecode
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        subprocess.run(args, check=True, env=env, capture_output=True)
        best = min(best, time.perf_counter() - t)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        best_cpu = min(best_cpu, after.ru_utime - before.ru_utime + after.ru_stime
                       - before.ru_stime)
    return best, best_cpu


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "joints.svg")
        rows = {
            "python -c pass (baseline)": wall([sys.executable, "-c", "pass"]),
            "python -c 'import numpy'": wall([sys.executable, "-c", "import numpy"]),
            "skeletal render examples/joints.json -o x.svg": wall(
                [sys.executable, "-m", "skeletal", "render", str(ROOT / "examples" / "joints.json"),
                 "-o", out]),
        }
    base, base_cpu = rows["python -c pass (baseline)"]
    print("Command line, start to finish (wall, CPU):")
    for name, (t, cpu) in rows.items():
        print(f"  {name:46s} {t * 1e3:6.0f} ms {t / base:5.1f}x baseline"
              f"  {cpu * 1e3:6.0f} ms CPU {cpu / max(base_cpu, 1e-3):5.1f}x baseline")


if __name__ == "__main__":
    main()
