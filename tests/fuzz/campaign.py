"""A long fuzz campaign: ``python -m tests.fuzz.campaign N [SEED]`` (from the repository
root, ``PYTHONPATH=src``).

Runs ``N`` in-process cases (documents built from the schema, mutated examples and
SVG definitions, through the API, each under the guard of :mod:`tests.fuzz.guard`)
and ``N // 20`` command-line cases in child processes (mutated examples rendered
by ``skeletal render``, so that a crash of compiled code or a hang is seen as
such), then prints the count of every outcome class and the first failures.
"""

from __future__ import annotations

import collections
import json
import random
import sys
import tempfile
import warnings
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis.errors import NonInteractiveExampleWarning

from tests.fuzz.guard import FAILURES, render_document, render_svg_stroke, run_case
from tests.fuzz.mutate import (
    example_documents,
    example_svgs,
    load_example,
    mutate_document,
    mutate_svg,
)
from tests.fuzz.strategies import documents
from tests.reliability.helpers import run_cli

FORMATS = (".svg", ".svg", ".json", ".png")


def _schema_cases(n: int, seed: int) -> list:
    found: list = []

    @settings(max_examples=n, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(doc=documents())
    def collect(doc):
        found.append(doc)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NonInteractiveExampleWarning)
        collect()
    return found


def main(argv: list[str]) -> int:
    n = int(argv[0]) if argv else 1000
    seed = int(argv[1]) if len(argv) > 1 else 0
    rng = random.Random(seed)
    counts: collections.Counter = collections.Counter()
    failures: list[str] = []
    docs, svgs = example_documents(), example_svgs()
    schema = iter(_schema_cases(n // 3, seed))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for i in range(n):
            kind = ("schema", "mutated", "svg")[i % 3]
            fmt = rng.choice(FORMATS)
            if kind == "schema":
                doc = next(schema, None)
                if doc is None:
                    continue
                work = render_document(doc, fmt)
            elif kind == "mutated":
                source = rng.choice(docs)
                doc = mutate_document(load_example(source), rng, rng.randint(1, 4))
                work = render_document(doc, fmt, base_dir=source.parent)
            else:
                source = rng.choice(svgs)
                text = mutate_svg(source.read_text(encoding="utf-8"), rng, rng.randint(1, 4))
                fmt = ".svg"
                work = render_svg_stroke(text, tmp, fmt)
            outcome, detail = run_case(work, fmt)
            counts[(kind, outcome)] += 1
            if outcome in FAILURES:
                failures.append(f"{kind} #{i}: {outcome}: {detail}")
                print(f"FAILURE {kind} #{i}: {outcome}: {detail[:300]}", flush=True)
            if (i + 1) % 250 == 0:
                so_far = collections.Counter(o for (_, o) in counts.elements())
                print(f"{i + 1} cases: {dict(so_far)}", flush=True)
        for i in range(max(1, n // 20)):
            source = rng.choice(docs)
            doc = mutate_document(load_example(source), rng, rng.randint(1, 4))
            path = source.parent / f".fuzz-{seed}-{i}.json"
            out = tmp / f"out{i}{rng.choice(FORMATS)}"
            try:
                path.write_text(json.dumps(doc))
                result = run_cli(["render", path, "-o", out, "--limit", "256M"], out,
                                 timeout=60)
            finally:
                path.unlink(missing_ok=True)
            counts[("cli", result.kind)] += 1
            if result.kind not in ("ok", "refused"):
                failures.append(f"cli #{i} ({source.name}): {result}")
    total = sum(counts.values())
    print(f"{total} cases (seed {seed})")
    for (kind, outcome), count in sorted(counts.items()):
        print(f"  {kind:8s} {outcome:12s} {count}")
    for line in failures[:30]:
        print("FAILURE", line[:600])
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
