"""The work budget's estimates against measured memory (DESIGN §9).

Each case runs in a fresh interpreter: after a warm-up (imports, compiled
kernels, caches), the document's picture is drawn inside a budget and the
growth of peak resident memory is compared with the bytes the budget charged.
The kernel's peak (``VmHWM``) is reset after the warm-up
(``/proc/self/clear_refs``), since a warm-up that compiles kernels for the
first time peaks higher than the case. The estimate must cover the peak (never
below it, so the default 1 GB keeps documents under about 1 GB) and stay
within a factor of it (so that legitimate documents near the limit are not
refused).
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.reliability.helpers import EXAMPLES, env

_MEASURE = r"""
import gc, json, sys
import skeletal
from skeletal.api import picture
from skeletal.limits import work_budget
def status(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith(key))
doc, tolerance, warm = json.loads(sys.argv[1])
for name in warm:
    picture(skeletal.load(name))
loaded = skeletal.load(doc, base_dir=warm[0].rsplit("/", 1)[0])
gc.collect()
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")  # peak resident set := current
before = status("VmRSS:")
with work_budget(4 << 30) as budget:
    picture(loaded, tolerance)
print(json.dumps([budget.used, status("VmHWM:") - before]))
"""

WARM = [str(EXAMPLES / n) for n in ("joints.json", "circle_ifs.json", "image_flesh.json",
                                     "gallery/fig03_ribbon.json")]


def _example(name):
    return json.loads((EXAMPLES / name).read_text())


def _ifs():
    doc = _example("circle_ifs.json")
    doc["strokes"]["circle"]["recursion"]["points"] = 400_000
    return doc, 0.05


def _tree():
    doc = _example("tree.json")
    recursion = doc["strokes"]["tree"]["recursion"]
    recursion["depth"] = recursion.get("depth", 4) + 1
    return doc, 0.05


def _image():
    doc = _example("image_flesh.json")
    return doc, 2e-4


@pytest.mark.parametrize("case", [_ifs, _tree, _image], ids=["ifs", "expand", "image"])
def test_the_estimate_covers_the_peak_within_a_factor(case):
    doc, tolerance = case()
    p = subprocess.run([sys.executable, "-c", _MEASURE, json.dumps([doc, tolerance, WARM])],
                       capture_output=True, text=True, env=env(), timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    charged, peak = json.loads(p.stdout.splitlines()[-1])
    assert peak > 30 * 2**20, f"too small a case to measure: {peak / 2**20:.0f} MB"
    ratio = charged / peak
    assert 1.0 <= ratio <= 2.5, f"charged {charged / 2**20:.0f} MB for a peak of " \
                                f"{peak / 2**20:.0f} MB (×{ratio:.2f})"
