"""The work budget's estimates against measured memory (DESIGN §9).

Each case runs in a fresh interpreter: after a warm-up (imports, compiled
kernels, caches), the document's picture is drawn inside a budget and the
growth of peak resident memory (``ru_maxrss``) is compared with the bytes the
budget charged. The estimate must cover the peak (never below it, so the
default 1 GB keeps documents under about 1 GB) and stay within a factor of
it (so that legitimate documents near the limit are not refused).
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.reliability.helpers import EXAMPLES, env

_MEASURE = r"""
import json, resource, sys
import skeletal
from skeletal.api import picture
from skeletal.limits import work_budget
doc, tolerance, warm = json.loads(sys.argv[1])
for name in warm:
    picture(skeletal.load(name))
loaded = skeletal.load(doc, base_dir=warm[0].rsplit("/", 1)[0])
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
with work_budget(4 << 30) as budget:
    picture(loaded, tolerance)
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps([budget.used, after - before]))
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
