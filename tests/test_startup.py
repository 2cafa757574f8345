"""A small document on the command line never loads numba (DESIGN §4: start-up).

Each compiled loop runs compiled only once numba is loaded or its input reaches
the loop's threshold (:func:`skeletal.compiled.use_compiled`); a loop that
imported its compiled module before asking would load numba (~0.3 s, and more
for cache loads) for every small document.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

SCRIPT = """
import sys
from skeletal.cli import main
code = main(["render", sys.argv[1], "-o", sys.argv[2]])
print(code, "numba" in sys.modules)
"""


def test_rendering_a_small_document_does_not_load_numba(tmp_path):
    out = tmp_path / "joints.svg"
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(EXAMPLES / "joints.json"), str(out)],
                         capture_output=True, text=True, timeout=120, check=True)
    assert run.stdout.split() == ["0", "False"], run.stdout + run.stderr
    assert out.read_bytes().startswith(b"<?xml") or b"<svg" in out.read_bytes()[:200]
