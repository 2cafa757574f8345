"""The progress bar: drawn on a terminal only."""

import io

from skeletal.animate.progress import WIDTH, Progress
from skeletal.animate.render import animate


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_bar_on_a_terminal(doc, tmp_path):
    term = Terminal()
    animate(doc, f"{tmp_path}/frames/", progress_stream=term)
    text = term.getvalue()
    assert text.endswith(f"\r[{'#' * WIDTH}] 10/10 frames\n")
    assert text.startswith(f"\r[{'-' * WIDTH}] 0/10 frames")


def test_no_bar_elsewhere(doc, tmp_path):
    pipe = io.StringIO()
    animate(doc, f"{tmp_path}/frames/", progress_stream=pipe)
    assert pipe.getvalue() == ""
    with Progress(3, stream=pipe) as bar:
        bar.advance(3)
    assert pipe.getvalue() == ""
