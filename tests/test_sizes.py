"""Modules and functions of ``src/skeletal`` stay small (DESIGN §4.7): at most
``MAX_MODULE_LINES`` lines a module and ``MAX_FUNCTION_LINES`` a function (from its
``def`` line to its last line, nested functions included)."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "skeletal"
MAX_MODULE_LINES = 800
MAX_FUNCTION_LINES = 80

#: ``"module.py:function"`` allowed past the limit, each with its reason. Empty today.
FUNCTION_EXCEPTIONS: dict[str, str] = {}
#: Modules allowed past the limit, each with its reason. Empty today.
MODULE_EXCEPTIONS: dict[str, str] = {}


def sources() -> list[Path]:
    return sorted(SRC.rglob("*.py"))


def long_functions(path: Path, limit: int) -> list[tuple[str, int]]:
    """``(name, lines)`` of every function (methods and nested ones included) of ``path``
    longer than ``limit`` lines."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            lines = node.end_lineno - node.lineno + 1
            if lines > limit:
                out.append((node.name, lines))
    return out


def test_no_module_is_too_long():
    too_long = {}
    for path in sources():
        name = str(path.relative_to(SRC))
        lines = len(path.read_text(encoding="utf-8").splitlines())
        if lines > MAX_MODULE_LINES and name not in MODULE_EXCEPTIONS:
            too_long[name] = lines
    assert not too_long, f"modules over {MAX_MODULE_LINES} lines: {too_long}"


def test_no_function_is_too_long():
    too_long = {}
    for path in sources():
        for name, lines in long_functions(path, MAX_FUNCTION_LINES):
            key = f"{path.relative_to(SRC)}:{name}"
            if key not in FUNCTION_EXCEPTIONS:
                too_long[key] = lines
    assert not too_long, f"functions over {MAX_FUNCTION_LINES} lines: {too_long}"


def test_the_exceptions_are_still_needed():
    """An exception that no longer applies is removed, so the list stays short."""
    for key in FUNCTION_EXCEPTIONS:
        module, name = key.split(":")
        assert any(n == name for n, _ in long_functions(SRC / module, MAX_FUNCTION_LINES)), key
    for module in MODULE_EXCEPTIONS:
        assert len((SRC / module).read_text(encoding="utf-8").splitlines()) > MAX_MODULE_LINES


def test_the_measure_sees_a_long_function(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES))
    path = tmp_path / "m.py"
    path.write_text(f"def f():\n{body}\n\n\ndef g():\n    return 1\n", encoding="utf-8")
    assert long_functions(path, MAX_FUNCTION_LINES) == [("f", MAX_FUNCTION_LINES + 1)]
