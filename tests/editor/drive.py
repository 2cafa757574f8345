"""Driving the editor page: stylus and mouse input through the Chrome DevTools
Protocol (``Input.dispatchMouseEvent`` with ``pointerType``, ``force`` and
``tiltX``/``tiltY``), positions given in page units of the canvas."""

from __future__ import annotations

import math
import re

import numpy as np

TO_SCREEN = """([x, y]) => {
  const m = document.querySelector('[data-testid=canvas]').getScreenCTM();
  return [m.a * x + m.c * y + m.e, m.b * x + m.d * y + m.f];
}"""


class Input:
    """Synthetic pointer input on ``page``."""

    def __init__(self, page):
        self.page = page
        self.cdp = page.context.new_cdp_session(page)

    def screen(self, x: float, y: float) -> tuple[float, float]:
        return tuple(self.page.evaluate(TO_SCREEN, [x, y]))

    def _event(self, kind, x, y, *, pointer="pen", force=0.5, tilt=(0, 0), buttons=1,
               clicks=1, modifiers=0):
        sx, sy = self.screen(x, y)
        params = {"type": kind, "x": sx, "y": sy, "button": "left", "buttons": buttons,
                  "clickCount": clicks, "pointerType": pointer, "modifiers": modifiers}
        if pointer == "pen":
            params.update(force=force, tiltX=int(tilt[0]), tiltY=int(tilt[1]))
        self.cdp.send("Input.dispatchMouseEvent", params)

    def stroke(self, samples, pointer="pen", modifiers=0):
        """Press at the first sample, move through all, release at the last.

        ``samples`` are ``(x, y)`` or ``(x, y, pressure, tiltX, tiltY)`` in page units.
        """
        rows = [tuple(s) + (0.5, 0, 0)[len(s) - 2:] for s in samples]
        x, y, f, tx, ty = rows[0]
        self._event("mousePressed", x, y, pointer=pointer, force=f, tilt=(tx, ty),
                    modifiers=modifiers)
        for x, y, f, tx, ty in rows[1:]:
            self._event("mouseMoved", x, y, pointer=pointer, force=f, tilt=(tx, ty),
                        modifiers=modifiers)
        x, y, f, tx, ty = rows[-1]
        self._event("mouseReleased", x, y, pointer=pointer, force=0.0, tilt=(tx, ty),
                    buttons=0, modifiers=modifiers)

    def click(self, x, y, clicks=1, modifiers=0):
        for c in range(1, clicks + 1):
            self._event("mousePressed", x, y, pointer="mouse", clicks=c, modifiers=modifiers)
            self._event("mouseReleased", x, y, pointer="mouse", buttons=0, clicks=c,
                        modifiers=modifiers)

    def press(self, x, y):
        self._event("mousePressed", x, y, pointer="mouse")

    def move(self, x, y):
        self._event("mouseMoved", x, y, pointer="mouse")

    def release(self, x, y):
        self._event("mouseReleased", x, y, pointer="mouse", buttons=0)

    def drag(self, start, end, steps=8):
        pts = [(start[0] + (end[0] - start[0]) * k / steps,
                start[1] + (end[1] - start[1]) * k / steps) for k in range(steps + 1)]
        self.stroke(pts, pointer="mouse")


def wave(x0, y0, length, amp, n=60, pressure=(0.5, 0.5), tilt=(0, 0)):
    """Samples along a sine wave with pressure ramping from ``pressure[0]`` to ``[1]``."""
    out = []
    for k in range(n):
        t = k / (n - 1)
        out.append((x0 + length * t, y0 + amp * math.sin(2 * math.pi * t),
                    pressure[0] + (pressure[1] - pressure[0]) * t, tilt[0], tilt[1]))
    return out


_NUMBER = re.compile(r"-?\d*\.?\d+(?:e-?\d+)?")


def page_rings(page, index: int) -> list[np.ndarray]:
    """The rings the page draws for item ``index`` (its ``<path>`` data, straight segments)."""
    ds = page.eval_on_selector_all(f'[data-testid=canvas] #items [data-item="{index}"] path',
                                   "els => els.map(e => e.getAttribute('d'))")
    rings = []
    for d in ds:
        for part in d.split("M")[1:]:
            values = [float(v) for v in _NUMBER.findall(part)]
            rings.append(np.array(values).reshape(-1, 2))
    return rings


def item_count(page) -> int:
    return page.eval_on_selector_all("[data-testid=canvas] #items [data-item]", "e => e.length")
