"""Command-line start-to-finish benchmark: ``skeletal render`` of a small document.

Renders ``examples/joints.json`` to SVG in a fresh process, beside two
baselines from the same run: an empty Python process and one that only
imports numpy. Wall times are the best of five runs.

Run as ``python bench/bench_cli.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def wall(args, repeats=5) -> float:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run(args, check=True, env=env, capture_output=True)
        best = min(best, time.perf_counter() - t)
    return best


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
    base = rows["python -c pass (baseline)"]
    print("Command line, start to finish:")
    for name, t in rows.items():
        print(f"  {name:46s} {t * 1e3:8.0f} ms  {t / base:5.1f}x baseline")


if __name__ == "__main__":
    main()
