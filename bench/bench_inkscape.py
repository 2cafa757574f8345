"""Inkscape's Pattern Along Path workload, skeletal against Inkscape on the same jobs.

20 jobs of the tool's ``bench_wavy_patternalongpath`` set (a ~5,000-vertex
wavy flesh, box 100 × 20, along a 200-segment polyline, width 20), written
by ``shared/tools/inkscape_pattern_along_path.py --write-examples``. Inkscape
runs headlessly through that tool (``--time``: one document of all jobs, less
an empty document's start-up, per job); skeletal loads each job as a document
dict, draws it and writes SVG with fitted cubics (tolerance 0.05: the output
is within 0.05 page units of the exact deformation), one thread. Prints both
per-job times (Inkscape is the baseline of the same run) and the output node
counts (segments per job), for both output paths: cubics fitted to the bent
polylines, and flesh mapped directly to cubics (``Application.curves``,
:mod:`skeletal.deform.cubic_map`). Skips with a message where Inkscape or the
tool is absent.

Run as ``python bench/bench_inkscape.py [--jobs N]``.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import shapely

import skeletal
from skeletal.api import render_bytes
from skeletal.deform.apply import apply
from skeletal.deform.mapping import point_stages
from skeletal.deform.smooth_path import kernel_regimes
from skeletal.geometry.svgpath import parse_path

ROOT = Path(__file__).resolve().parents[1]
TOOL_PLACES = [ROOT.parent / "shared" / "tools", ROOT.parent.parent / "shared" / "tools"]


def tool() -> Path | None:
    for folder in TOOL_PLACES:
        path = folder / "inkscape_pattern_along_path.py"
        if path.is_file():
            return path
    return None


def as_document(job: dict) -> dict:
    x0, x1, y0, y1 = job["box"]
    mid = 0.5 * (y0 + y1)
    flesh = [{"type": "path", "d": d} for d in job["flesh"]]
    return {"skeletal": 1, "canvas": {"width": 1200, "height": 1200},
            "strokes": {"flesh": {"backbone": [[x0, mid], [x1, mid]], "thickness": y1 - y0,
                                  "flesh": flesh}},
            "items": [{"type": "application", "stroke": "flesh", "path": job["skeleton"],
                       "width": job["width"], "joint": "mitre"}]}


def segments(svg: str) -> int:
    """Segments in SVG path data written by skeletal (``C``/``L`` runs of numbers)."""
    count = 0
    for d in re.findall(r' d="([^"]+)"', svg):
        for letter, args in re.findall(r"([MLCZ])([^MLCZ]*)", d):
            n = len(re.findall(r"-?(?:\d+\.?\d*|\.\d+)", args))
            count += {"M": 0, "Z": 1, "L": n // 2, "C": n // 6}[letter]
    return count


def _polylines(cubics: np.ndarray, n: int) -> np.ndarray:
    """Segments ``(k, 2, 2)`` of every cubic ``(m, 4, 2)`` cut into ``n`` equal parameter steps."""
    t = np.linspace(0.0, 1.0, n + 1)[:, None, None]
    c = cubics[None]
    s = 1.0 - t
    p = (s**3 * c[:, :, 0] + 3 * s * s * t * c[:, :, 1] + 3 * s * t * t * c[:, :, 2]
         + t**3 * c[:, :, 3])
    return np.stack([p[:-1], p[1:]], axis=2).reshape(-1, 2, 2)


def _directed(points: np.ndarray, segs: np.ndarray) -> float:
    """Largest distance from ``points`` to the nearest of segments ``segs`` (shapely)."""
    tree = shapely.STRtree(shapely.linestrings(segs))
    _, d = tree.query_nearest(shapely.points(points), return_distance=True, all_matches=False)
    return float(d.max())


def _dense_image(stages, cubics: np.ndarray, spacing: float) -> np.ndarray:
    """Segments ``(k, 2, 2)`` of the images under the point map ``stages`` (straight frame,
    path, kernel: :func:`point_stages`) of every cubic, cut until each image chord is at
    most ``spacing`` long and the kernel's smooth piece is the same at both ends of every
    parameter step (:func:`kernel_regimes` with every vertex of the bent path as a
    kink: halving the steps where it differs, down to 1e-14 of the parameter). The map
    bends sharply there: at a concave corner whose no-fold clamp binds, the images of
    constant ``Y`` turn back in a narrow needle whose tip, ``C + (m/b)·B``, a chord test
    alone misses (by 0.17 on bench_pipeline's case), and where the clamp starts to bind
    a crossing line can turn back likewise.
    After 60 halvings a chord still longer spans a jump of the map and is kept."""
    straight, bp, kernel = stages
    seg = np.repeat(np.arange(len(cubics)), 8)
    t0 = np.tile(np.arange(8) / 8, len(cubics))
    t1 = t0 + 1 / 8
    out = []
    for _ in range(60):
        X0, Y0 = straight(_at(cubics[seg], t0))
        X1, Y1 = straight(_at(cubics[seg], t1))
        a, b = kernel(bp, X0, Y0), kernel(bp, X1, Y1)
        cross = kernel_regimes(bp, bp.S, X0, Y0) != kernel_regimes(bp, bp.S, X1, Y1)
        long = (np.hypot(*(b - a).T) > spacing) | (cross & (t1 - t0 > 1e-14))
        out.append(np.stack([a[~long], b[~long]], axis=1))
        if not long.any():
            break
        mid = 0.5 * (t0[long] + t1[long])
        seg, t0, t1 = (np.concatenate([seg[long], seg[long]]), np.concatenate([t0[long], mid]),
                       np.concatenate([mid, t1[long]]))
    else:  # jumps of the map (a tear at a corner): bridged, as drawn
        out.append(np.stack([a[long], b[long]], axis=1))
    return np.concatenate(out)


def _at(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    t = t[:, None]
    s = 1.0 - t
    return s**3 * c[:, 0] + 3 * s * s * t * c[:, 1] + 3 * s * t * t * c[:, 2] + t**3 * c[:, 3]


def written_error(doc: dict, svg: str, curves: bool) -> float:
    """Largest distance both ways between the outlines written in ``svg`` (parsed back) and
    the exact deformation of the document's flesh: the application's own point map
    (``curves`` as drawn: its path flattened as that drawing's), every flesh segment's
    image cut into chords of at most 0.02 page units and at every vertex of the bent path
    (:func:`_dense_image`)."""
    loaded = skeletal.load(doc)
    exact = []
    for item in loaded.items:
        stages = point_stages(replace(item, curves=curves))
        for shape in item.stroke.shapes:
            for sp in shape.subpaths:
                exact.append(_dense_image(stages, sp.cubics(), 0.02))
    ex = np.concatenate(exact)
    written = np.concatenate([_polylines(sp.cubics(), 64)
                              for d in re.findall(r' d="([^"]+)"', svg)
                              for sp in parse_path(d) if sp.segment_count])
    return max(_directed(written[:, 0], ex), _directed(ex[:, 0], written))


def direct_picture(doc: dict):
    """The document's applications drawn with their flesh mapped directly to cubics."""
    loaded = skeletal.load(doc)
    return skeletal.Picture.concat([apply(replace(item, curves=True)) for item in loaded.items])


def main(jobs_wanted: int = 20):
    path = tool()
    if path is None or shutil.which("inkscape") is None:
        print("Inkscape benchmark skipped: needs `inkscape` on PATH and "
              "shared/tools/inkscape_pattern_along_path.py beside the repository")
        return
    try:
        import numba

        numba.set_num_threads(1)
    except ImportError:
        pass
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        subprocess.run([sys.executable, str(path), "--write-examples", str(tmp)], check=True,
                       capture_output=True)
        jobs = json.loads((tmp / "bench_wavy_patternalongpath.json").read_text())[:jobs_wanted]
        (tmp / "jobs.json").write_text(json.dumps(jobs))
        subprocess.run([sys.executable, str(path), str(tmp / "jobs.json"), "--time",
                        "-o", str(tmp / "out.json")], check=True, capture_output=True)
        report = json.loads((tmp / "out.json").read_text())
    ink_per_job = report["timing"]["per_job_s"]
    ink_nodes = [j["n_segments"] for j in report["jobs"]]
    docs = [as_document(j) for j in jobs]
    render_bytes(skeletal.load(docs[0]).picture(), ".svg")  # compile and warm up
    times, nodes = [], []
    for doc in docs:
        t = time.perf_counter()
        svg = render_bytes(skeletal.load(doc).picture(), ".svg")
        times.append(time.perf_counter() - t)
        nodes.append(segments(svg.decode()))
    ours = sorted(times)[len(times) // 2]
    render_bytes(direct_picture(docs[0]), ".svg")
    dtimes, dnodes = [], []
    for doc in docs:
        t = time.perf_counter()
        svg = render_bytes(direct_picture(doc), ".svg")
        dtimes.append(time.perf_counter() - t)
        dnodes.append(segments(svg.decode()))
    direct = sorted(dtimes)[len(dtimes) // 2]
    fit_err = written_error(docs[0], render_bytes(skeletal.load(docs[0]).picture(),
                                                  ".svg").decode(), False)
    direct_err = written_error(docs[0], render_bytes(direct_picture(docs[0]), ".svg").decode(),
                               True)
    vertices = sum(len(re.findall(r"[LM]", d)) for d in jobs[0]["flesh"])
    print(f"Pattern Along Path, {len(jobs)} jobs ({vertices:,}-vertex wavy flesh, "
          f"200-segment skeleton), {report['inkscape']}:")
    print(f"  Inkscape (baseline), per job            {ink_per_job * 1e3:9.1f} ms  "
          f"{sum(ink_nodes) / len(ink_nodes):8.0f} segments/job")
    print(f"  skeletal load + picture + SVG, per job  {ours * 1e3:9.1f} ms  "
          f"{sum(nodes) / len(nodes):8.0f} segments/job  {ink_per_job / ours:6.1f}x faster")
    print(f"  skeletal, flesh mapped to cubics, per job {direct * 1e3:9.1f} ms  "
          f"{sum(dnodes) / len(dnodes):8.0f} segments/job  {ink_per_job / direct:6.1f}x faster")
    print(f"  largest distance to the exact deformation, both ways (job 1): fitted "
          f"{fit_err:.4f}, mapped directly {direct_err:.4f} (tolerance 0.05)")
    print("| | per job | segments per job | x Inkscape |")
    print("|---|---|---|---|")
    print(f"| Inkscape (baseline) | {ink_per_job * 1e3:.0f} ms | "
          f"{sum(ink_nodes) / len(ink_nodes):.0f} | 1 |")
    print(f"| skeletal, fitted cubics | {ours * 1e3:.0f} ms | {sum(nodes) / len(nodes):.0f} | "
          f"{ink_per_job / ours:.1f} |")
    print(f"| skeletal, cubics mapped directly | {direct * 1e3:.0f} ms | "
          f"{sum(dnodes) / len(dnodes):.0f} | {ink_per_job / direct:.1f} |")


if __name__ == "__main__":
    main(int(sys.argv[sys.argv.index("--jobs") + 1]) if "--jobs" in sys.argv else 20)
