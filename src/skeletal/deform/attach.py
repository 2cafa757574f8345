"""Resolving attachments between page applications: parents first, children moved
onto their parents' points (2-D models, DESIGN §7)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TypeVar

import numpy as np

from skeletal.deform.landing import anchor_landings, path_point
from skeletal.errors import InputError
from skeletal.geometry.path import LINE, Subpath, line_ctrl
from skeletal.model.application import Application
from skeletal.model.attachment import Attachment

T = TypeVar("T")


def attachment_order(links: dict[int, Attachment]) -> list[int]:
    """Children in an order where every parent comes before its children.

    Raises ``InputError`` (at the first child of the cycle) if parents form a cycle.
    """
    order: list[int] = []
    state: dict[int, int] = {}  # 1 visiting, 2 done

    def visit(i: int, chain: list[int]) -> None:
        if state.get(i) == 2:
            return
        if state.get(i) == 1:
            cycle = chain[chain.index(i):] + [i]
            raise InputError("expected attachments without cycles, got items "
                             + " → ".join(str(k) for k in cycle), str(cycle[0]))
        state[i] = 1
        if i in links:
            visit(links[i].parent, chain + [i])
            order.append(i)
        state[i] = 2

    for child in sorted(links):
        visit(child, [])
    return order


def attachment_point(parent: Application, link: Attachment) -> np.ndarray:
    """Where ``link`` puts its child's start on ``parent`` (page units)."""
    if link.anchor is not None:
        landing: np.ndarray = anchor_landings(parent, [link.anchor])[0]
        return landing
    return path_point(parent, 0.0 if link.at is None else link.at)


def moved_path(path: Subpath, point: np.ndarray, move: str) -> Subpath:
    """``path`` translated so that it starts at ``point`` (``move == "path"``), or with
    only its first node moved there (``"start"``; a first cubic's first control
    point moves along, so the start tangent is kept)."""
    d = np.asarray(point, dtype=np.float64) - path.start
    if move == "path":
        return path.transformed([[1.0, 0.0, d[0]], [0.0, 1.0, d[1]]])
    nodes = path.nodes().copy()
    nodes[0] += d
    if path.closed:
        nodes[-1] = nodes[0]
    ctrl = np.array(path.ctrl)
    ctrl[:, 2] = nodes[1:]
    lines = path.kinds == LINE
    ctrl[lines] = line_ctrl(nodes[:-1][lines], nodes[1:][lines])
    if path.kinds[0] != LINE:
        ctrl[0, 0] += d
    if path.closed and path.kinds[-1] != LINE:
        ctrl[-1, 1] += d
    return Subpath(nodes[0], path.kinds, ctrl, path.closed)


def resolve_attachments(items: Sequence[T], links: dict[int, Attachment]) -> list[T]:
    """``items`` with every attached application's path moved onto its parent's point,
    parents resolved before children (so moving a parent moves its whole chain)."""
    out = list(items)
    for i in attachment_order(links):
        link = links[i]
        parent, child = out[link.parent], out[i]
        if not isinstance(parent, Application) or not isinstance(child, Application):
            continue
        point = attachment_point(parent, link)
        out[i] = replace(child, path=moved_path(child.path, point, link.move))
    return out
