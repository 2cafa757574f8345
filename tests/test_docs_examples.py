"""The README's and the guide's examples run as written, and the files they name exist."""

from __future__ import annotations

import os
import re
import shlex
from pathlib import Path

import pytest

from skeletal.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
GUIDE = (ROOT / "docs" / "guide.md").read_text(encoding="utf-8")


def blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", text, re.S)


def section(text: str, title: str) -> str:
    """From the first heading that contains ``title`` (e.g. ``### 2.2 `skeletal apply```
    or ``### From Python``, numbers aside) to the next heading of its level or above
    (headings inside code blocks do not count)."""
    marks, _, words = title.partition(" ")
    words = re.sub(r"^[\d.]+ ", "", words)
    head = re.search(rf"^{marks} (?:[\d.]+ )?{re.escape(words)}", text, re.M)
    level = len(marks)
    lines = text[head.start():].splitlines(keepends=True)
    out, fenced = [lines[0]], False
    for line in lines[1:]:
        fenced ^= line.startswith("```")
        head = re.match(r"(#+) ", line)
        if not fenced and head and len(head.group(1)) <= level:
            break
        out.append(line)
    return "".join(out)


def commands(block: str) -> list[list[str]]:
    """``skeletal …`` command lines of a shell block (continuations joined, comments cut)."""
    out = []
    for line in block.replace("\\\n", " ").splitlines():
        words = shlex.split(line, comments=True)
        if words and words[0] == "skeletal":
            out.append(words[1:])
    return out


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder where ``examples/`` is the repository's; outputs land in it."""
    os.symlink(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    return tmp_path


# the guide's blocks continue each other
@pytest.mark.parametrize("code", blocks(README, "python") + [
    "\n".join(blocks(section(GUIDE, "### From Python"), "python"))])
def test_python_examples_run(code, workdir):
    exec(compile(code, "example", "exec"), {"__name__": "example"})


README_SH = [c for b in blocks(section(README, "## Use"), "sh") for c in commands(b)
             if c[0] in ("render", "apply")]
GUIDE_SH = [c for b in blocks(section(GUIDE, "### 2.2 `skeletal apply`"), "sh")
            for c in commands(b)]


@pytest.mark.parametrize("argv", README_SH + GUIDE_SH, ids=lambda a: " ".join(a[:2]))
def test_shell_examples_run(argv, workdir, capsys):
    assert main(argv) == 0, capsys.readouterr().err
    out = argv[argv.index("-o") + 1]
    assert (workdir / out).stat().st_size > 0


def test_linked_files_exist():
    for text, base in ((README, ROOT), (GUIDE, ROOT / "docs")):
        for target in re.findall(r"\]\(([^)#]+)\)", text):
            if "://" not in target:
                assert (base / target).exists(), target
