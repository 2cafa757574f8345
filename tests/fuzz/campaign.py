"""A long fuzz campaign: ``python -m tests.fuzz.campaign N [SEED] [KINDS]`` (from the
repository root, ``PYTHONPATH=src``).

Runs ``N`` cases in an isolated worker process (:mod:`tests.fuzz.isolated`:
a crash of compiled code, a hang in C or a memory blow-up is recorded as a
failure and the next case gets a fresh worker): documents built from the
schema, mutated examples, mutated SVG definitions (icons, Inkscape drawings,
the stroke library), SVG definitions built from the schema and mutated PNG
images, in turn; then ``N // 20``
command-line cases (mutated examples rendered by ``skeletal render`` in child
processes). ``KINDS`` (comma-separated, default all of ``schema,mutated,svg,svgdef,png``)
restricts the in-process kinds, keeping each case's random draws, so that a
failure seen in a full run is found again with the same seed. Prints every
failure as it is found (its input kept in a temporary folder), then the count
of every outcome class; ``python -m tests.fuzz.campaign replay FOLDER`` runs
the kept inputs again.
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
from hypothesis import seed as seed_
from hypothesis.errors import NonInteractiveExampleWarning

from tests.fuzz.guard import FAILURES
from tests.fuzz.isolated import Runner
from tests.fuzz.mutate import (
    example_documents,
    example_pngs,
    example_svgs,
    load_example,
    mutate_document,
    mutate_png,
    mutate_svg,
)
from tests.fuzz.strategies import documents, svg_definitions
from tests.reliability.helpers import run_cli

FORMATS = (".svg", ".svg", ".json", ".png")
KINDS = ("schema", "mutated", "svg", "svgdef", "png")


def _drawn(strategy, n: int, seed: int) -> list:
    """``n`` examples of a hypothesis ``strategy`` (the same ones for the same ``seed``)."""
    found: list = []

    @seed_(seed)
    @settings(max_examples=n, database=None, deadline=None, derandomize=False,
              suppress_health_check=list(HealthCheck))
    @given(value=strategy)
    def collect(value):
        found.append(value)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NonInteractiveExampleWarning)
        collect()
    return found


def cases(n: int, seed: int):
    """``(index, kind, name, args, fmt)`` of the ``n`` in-process cases of ``seed``."""
    rng = random.Random(seed)
    docs, svgs, pngs = example_documents(), example_svgs(), example_pngs()
    schema = iter(_drawn(documents(), n // len(KINDS) + 1, seed))
    built = iter(_drawn(svg_definitions(), n // len(KINDS) + 1, seed))
    for i in range(n):
        kind = KINDS[i % len(KINDS)]
        fmt = rng.choice(FORMATS)
        if kind == "schema":
            doc = next(schema, None)
            if doc is not None:
                yield i, kind, "document", (doc, fmt, None), fmt
        elif kind == "mutated":
            source = rng.choice(docs)
            doc = mutate_document(load_example(source), rng, rng.randint(1, 4))
            yield i, kind, "document", (doc, fmt, str(source.parent)), fmt
        elif kind == "svgdef":
            text = next(built, None)
            if text is not None:
                yield i, kind, "svg", (text,), ".svg"
        elif kind == "svg":
            source = rng.choice(svgs)
            text = mutate_svg(source.read_text(encoding="utf-8"), rng, rng.randint(1, 4))
            yield i, kind, "svg", (text,), ".svg"
        else:
            source = rng.choice(pngs)
            yield i, kind, "png", (mutate_png(source.read_bytes(), rng, rng.randint(1, 3)),
                                   fmt), fmt


def _cli_cases(n: int, seed: int, counts, failures, tmp: Path) -> None:
    rng = random.Random(seed)
    docs = example_documents()
    for i in range(n):
        source = rng.choice(docs)
        doc = mutate_document(load_example(source), rng, rng.randint(1, 4))
        path = source.parent / f".fuzz-{seed}-{i}.json"
        out = tmp / f"out{i}{rng.choice(FORMATS)}"
        try:
            path.write_text(json.dumps(doc))
            result = run_cli(["render", path, "-o", out, "--limit", "256M"], out, timeout=30)
        finally:
            path.unlink(missing_ok=True)
        counts[("cli", result.kind)] += 1
        if result.kind not in ("ok", "refused"):
            line = f"cli #{i} ({source.name}): {result}"
            failures.append(line)
            print("FAILURE", line[:600], flush=True)


def replay(folder: Path) -> int:
    """Run the failing inputs a campaign kept in ``folder`` again; 1 if any still fails."""
    failed = 0
    with Runner() as runner:
        for path in sorted(folder.iterdir()):
            if path.suffix == ".json":
                case = json.loads(path.read_text())
                name, args, fmt = "document", (case["document"], case["format"],
                                               case["base_dir"]), case["format"]
            elif path.suffix == ".svg":
                name, args, fmt = "svg", (path.read_text(encoding="utf-8"),), ".svg"
            else:
                name, args, fmt = "png", (path.read_bytes(), ".png"), ".png"
            outcome, detail = runner.run(name, args, fmt)
            failed += outcome in FAILURES
            print(f"{path.name}: {outcome}: {detail[:300]}", flush=True)
    return 1 if failed else 0


def main(argv: list[str]) -> int:
    if argv[:1] == ["replay"]:
        return replay(Path(argv[1]))
    n = int(argv[0]) if argv else 1000
    seed = int(argv[1]) if len(argv) > 1 else 0
    kinds = set(argv[2].split(",")) if len(argv) > 2 else set(KINDS)
    keep = Path(tempfile.mkdtemp(prefix="skeletal-fuzz-"))
    counts: collections.Counter = collections.Counter()
    failures: list[str] = []
    with Runner() as runner:
        for i, kind, name, args, fmt in cases(n, seed):
            if kind not in kinds:
                continue
            outcome, detail = runner.run(name, args, fmt)
            counts[(kind, outcome)] += 1
            if outcome in FAILURES:
                saved = _save(keep, i, name, args)
                failures.append(f"{kind} #{i}: {outcome}: {detail} [{saved}]")
                print(f"FAILURE {kind} #{i}: {outcome}: {detail[:300]} [{saved}]", flush=True)
            done = sum(counts.values())
            if done % 250 == 0:
                so_far = collections.Counter(o for (_, o) in counts.elements())
                print(f"{done} cases: {dict(so_far)}", flush=True)
    if "cli" in kinds or len(argv) <= 2:
        with tempfile.TemporaryDirectory() as tmp:
            _cli_cases(max(1, n // 20), seed, counts, failures, Path(tmp))
    total = sum(counts.values())
    print(f"{total} cases (seed {seed}); failing inputs kept in {keep}")
    for (kind, outcome), count in sorted(counts.items()):
        print(f"  {kind:8s} {outcome:12s} {count}")
    for line in failures[:30]:
        print("FAILURE", line[:600])
    return 1 if failures else 0


def _save(folder: Path, i: int, name: str, args: tuple) -> Path:
    """The failing input, written for replay (document JSON, SVG text or PNG bytes)."""
    if name == "document":
        path = folder / f"case{i}.json"
        path.write_text(json.dumps({"document": args[0], "format": args[1],
                                    "base_dir": args[2]}))
    elif name == "svg":
        path = folder / f"case{i}.svg"
        path.write_text(args[0], encoding="utf-8")
    else:
        path = folder / f"case{i}.png"
        path.write_bytes(args[0])
    return path


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
