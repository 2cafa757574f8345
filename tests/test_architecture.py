"""The import graph of ``src/skeletal`` follows DESIGN §4: one way, no cycles.

Every ``import`` statement counts, wherever it is (module level, inside
functions, under ``TYPE_CHECKING``): a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "skeletal"

#: DESIGN §4's layers, lowest first. A module may import modules of its own layer
#: (without cycles) and of lower layers, never of higher ones. Modules not listed
#: here are a test failure until they are placed.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "defaults", "suggest", "limits", "arrays", "cluster", "compiled"),
    ("geometry",),
    ("model",),
    ("deform",),
    ("recursive",),
    ("render",),
    ("io",),
    ("library",),
    ("api",),
    # applications built on the API, beside each other
    ("cli", "gallery", "demo", "editor", "font", "animate", "__main__", "__init__"),
)
LAYER_OF = {name: k for k, names in enumerate(LAYERS) for name in names}


def module_files() -> dict[str, Path]:
    out = {}
    for path in sorted((SRC / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__" and len(parts) > 1:
            parts.pop()
        out[".".join(parts)] = path
    return out


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The longest known module that ``name`` is or lies in."""
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def imports_of(module: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Project modules imported anywhere in ``path``."""
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = module.split(".")
                anchor = anchor if is_package else anchor[:-1]
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            # ``from pkg import sub`` imports the submodule ``pkg.sub`` when there is one
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                       for a in node.names]
        else:
            continue
        for target in targets:
            if target == PACKAGE or target.startswith(PACKAGE + "."):
                resolved = _resolve(target, modules)
                if resolved is not None and resolved != module:
                    found.add(resolved)
    return found


def graph() -> dict[str, set[str]]:
    modules = module_files()
    return {m: imports_of(m, p, modules) for m, p in modules.items()}


def layer(module: str) -> int | None:
    parts = module.split(".")
    key = parts[1] if len(parts) > 1 else "__init__"
    return LAYER_OF.get(key)


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected groups of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_every_module_has_a_layer():
    unplaced = sorted(m for m in graph() if layer(m) is None)
    assert not unplaced, f"modules outside DESIGN §4's layers (add them to LAYERS): {unplaced}"


def test_no_upward_imports():
    edges = graph()
    upward = sorted(f"{m} → {t}" for m, targets in edges.items() for t in targets
                    if None not in (layer(m), layer(t)) and layer(t) > layer(m))
    assert not upward, "imports against the one-way flow:\n" + "\n".join(upward)


def test_no_import_cycles():
    found = cycles(graph())
    assert not found, "import cycles:\n" + "\n".join(" ↔ ".join(c) for c in found)


def test_kernels_import_no_io_cli_or_web_code():
    """DESIGN §4: nothing in geometry, model or deform imports I/O, CLI or web code."""
    banned = ("skeletal.io", "skeletal.cli", "skeletal.api", "skeletal.editor",
              "fastapi", "uvicorn", "json", "argparse", "xml")
    modules = module_files()
    bad = []
    for m, path in modules.items():
        if layer(m) is None or layer(m) > LAYER_OF["deform"]:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            bad += [f"{m} → {n}" for n in names
                    if any(n == b or n.startswith(b + ".") for b in banned)]
    assert not bad, bad


# -- the checker itself --------------------------------------------------------------


def test_cycle_finder_finds_a_lazy_cycle(tmp_path):
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(edges) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.parametrize(("source", "expected"), [
    ("def f():\n    from skeletal.deform.apply import apply\n", {"skeletal.deform.apply"}),
    ("from skeletal import library\n", {"skeletal.library"}),
    ("from . import frame\n", {"skeletal.deform.frame"}),
    ("from ..model.stroke import Stroke\n", {"skeletal.model.stroke"}),
    ("import skeletal.geometry.path as p\n", {"skeletal.geometry.path"}),
    ("if TYPE_CHECKING:\n    import skeletal.api\n", {"skeletal.api"}),
])
def test_imports_are_found_everywhere(tmp_path, source, expected):
    path = tmp_path / "mod.py"
    path.write_text(source)
    found = imports_of("skeletal.deform.mod", path, module_files())
    assert found == expected


def test_cli_goes_through_the_api():
    """The command line reaches the library only through :mod:`skeletal.api` (plus the
    defaults, the errors, the hints and the other applications beside it)."""
    allowed = {"skeletal.api", "skeletal.defaults", "skeletal.errors", "skeletal.suggest"}
    edges = graph()
    around = sorted(t for t in edges["skeletal.cli"]
                    if t not in allowed and layer(t) != layer("skeletal.cli"))
    assert not around, around
