"""Frames on Dask: a two-worker local cluster gives the serial bytes; a scheduler that
cannot be reached is a one-line error with exit 2, quickly."""

import json

from skeletal.animate.cluster import render_frames
from skeletal.animate.frames import frame_jobs, load_animation
from skeletal.cli import main


def _frames(doc, **where) -> dict[int, bytes]:
    out = {}
    jobs = frame_jobs(load_animation(doc))
    render_frames(jobs, on_frame=lambda job, data: out.__setitem__(job.k, data), **where)
    return out


def test_two_local_workers_give_the_serial_bytes(doc):
    serial = _frames(doc)
    parallel = _frames(doc, workers=2)
    assert sorted(parallel) == list(range(10))
    assert parallel == serial


def test_unreachable_scheduler_exits_2(doc, tmp_path, capsys):
    path = tmp_path / "doc.json"
    path.write_text(json.dumps(doc))
    status = main(["animate", str(path), "-o", str(tmp_path / "a.gif"),
                   "--scheduler", "tcp://127.0.0.1:9"])
    assert status == 2  # connecting gives up after skeletal.cluster.CONNECT_TIMEOUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot reach the Dask scheduler" in err[0]
    assert [p.name for p in tmp_path.iterdir()] == ["doc.json"]
