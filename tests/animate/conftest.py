"""Small animated documents shared by the animation tests."""

import copy

import pytest

BAR = {
    "backbone": [[0, 0], [100, 0]], "thickness": 20,
    "anchors": {"tip": {"at": "end"}, "mid": {"at": [50, 5]}},
    "flesh": [
        {"type": "polygon", "points": [[0, -10], [100, -10], [100, 10], [0, 10]],
         "fill": "#2a6fdb"},
        # dots sitting exactly on the anchor-origins: where the flesh puts them is
        # an independent record of where the anchor-origins land
        {"type": "points", "points": [[100, 0]], "radius": 2, "fill": "#e63946",
         "anchor": "tip"},
        {"type": "points", "points": [[50, 5]], "radius": 2, "fill": "#111111",
         "anchor": "mid"},
    ],
}

DOC = {
    "skeletal": 1,
    "canvas": {"width": 200, "height": 120, "background": "#ffffff"},
    "timeline": {"duration": 1, "fps": 10},
    "strokes": {"bar": BAR},
    "items": [
        {"type": "application", "stroke": "bar", "id": "arm",
         "animate": {
             "path": [[0, "M 20 60 C 60 20 100 100 140 60"],
                      [1, "M 20 60 C 60 100 100 20 180 60"]],
             "width": [[0, 10], [0.5, 30, "ease-in-out"], [1, 10]]}},
        {"type": "application", "stroke": "bar", "id": "hand", "path": "M 0 0 L 20 -20",
         "width": 6, "attach": {"to": "arm", "anchor": "tip"}},
        {"type": "application", "stroke": "bar", "path": "M 0 0 L 10 20", "width": 4,
         "attach": {"to": "hand", "anchor": "mid"}},
    ],
}


@pytest.fixture
def doc():
    return copy.deepcopy(DOC)
