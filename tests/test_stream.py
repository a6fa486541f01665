"""sixr.stream: chunked IK / nearest IK / FK into caller-given outputs — identical to
the in-memory calls for every chunk size, every input and output kind, bounded
memory."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import zarr

import sixr
from sixr import stream
from sixr.robot import NEAREST_CHUNK

FIELDS = stream.IK_FIELDS


def poses(robot: sixr.Robot, n: int, seed: int = 0) -> np.ndarray:
    """Reachable poses, with a few out-of-reach and invalid rows mixed in."""
    rng = np.random.default_rng(seed)
    T = robot.fk(rng.uniform(-np.pi, np.pi, (n, 6)))
    T[::17, :3, 3] *= 50.0  # unreachable
    T[5::23, 0, 0] = np.nan  # invalid
    return T


def same(sol: sixr.IKSolutions, get: Any, fields: tuple[str, ...] = FIELDS) -> None:
    for f in fields:
        a, b = getattr(sol, f), get(f)
        assert b.shape == a.shape, f
        assert np.array_equal(a, b, equal_nan=True), f


@pytest.mark.parametrize("name", ["ur5", "seed"])
@pytest.mark.parametrize("chunk", [1, 3, 7, 64, 1000, 5000])
def test_ik_equals_the_in_memory_call_for_every_chunk(name: str, chunk: int) -> None:
    robot = sixr.Robot.builtin(name)
    T = poses(robot, 1000)
    full = robot.ik(T)
    out = {f: np.empty(stream.field_shape(f, 1000, 8), getattr(full, f).dtype) for f in FIELDS}
    s = stream.ik(robot, T, out, chunk=chunk)
    same(full, out.__getitem__)
    assert s.n == 1000 and s.chunks == -(-1000 // chunk)
    assert s.solutions == int(full.count.sum())
    assert s.status_counts == {
        sixr.Status(v).name: int((full.status == v).sum()) for v in np.unique(full.status)
    }


def test_general_solver_q_ref_and_approximate() -> None:
    robot = sixr.Robot.puma560()
    T = poses(robot, 60, seed=1)
    ref = np.random.default_rng(2).uniform(-1, 1, (60, 6))
    for kwargs in (
        {"solver": "general"},
        {"q_ref": ref},
        {"q_ref": ref[0]},
        {"approximate": True, "max_deviation": 0.5},
    ):
        full = robot.ik(T, **kwargs)
        k = full.q.shape[1]
        got: dict[str, np.ndarray] = {}

        def collect(start: int, stop: int, sol: sixr.IKSolutions, got: dict = got) -> None:
            for f in FIELDS:
                got.setdefault(f, []).append(getattr(sol, f))  # type: ignore[attr-defined]

        stream.ik(robot, T, collect, chunk=7, **kwargs)
        same(full, lambda f, got=got: np.concatenate(got[f]))
        assert k in (8, 16)


def test_files_in_and_out(tmp_path: Path) -> None:
    """.npy and .csv inputs ((N, 4, 4) and (N, 16)), memmap and zarr inputs; outputs
    to a directory, .npz, .zarr, open_memmap arrays; all equal the in-memory call."""
    robot = sixr.Robot.irb2400()
    T = poses(robot, 500, seed=3)
    full = robot.ik(T)
    np.save(tmp_path / "T.npy", T)
    np.save(tmp_path / "T16.npy", T.reshape(500, 16))
    np.savetxt(tmp_path / "T.csv", T.reshape(500, 16), delimiter=",", fmt="%.17g", header="poses")
    z = zarr.open_array(
        str(tmp_path / "Tin.zarr"), mode="w", shape=T.shape, chunks=(64, 4, 4), dtype="f8"
    )
    z[:] = T
    inputs = [
        T,
        tmp_path / "T.npy",
        str(tmp_path / "T16.npy"),
        tmp_path / "T.csv",
        np.load(tmp_path / "T.npy", mmap_mode="r"),
        z,
        T.reshape(500, 16),
    ]
    for i, src in enumerate(inputs):
        stream.ik(robot, src, tmp_path / f"dir{i}", chunk=97, fields=FIELDS)
        same(full, lambda f, i=i: np.load(tmp_path / f"dir{i}" / f"{f}.npy"))
    stream.ik(robot, T, tmp_path / "r.npz", chunk=97)
    with np.load(tmp_path / "r.npz") as data:
        assert sorted(data.files) == sorted(stream.DEFAULT_FIELDS)
        same(full, data.__getitem__, stream.DEFAULT_FIELDS)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".r.npz")]  # no temp left
    stream.ik(robot, T, tmp_path / "r.zarr", chunk=97, fields=("q", "status"))
    g = zarr.open_group(str(tmp_path / "r.zarr"), mode="r")
    same(full, lambda f: g[f][:], ("q", "status"))
    mm = {
        f: np.lib.format.open_memmap(
            tmp_path / f"mm_{f}.npy",
            mode="w+",
            dtype=getattr(full, f).dtype,
            shape=getattr(full, f).shape,
        )
        for f in ("q", "count")
    }
    stream.ik(robot, tmp_path / "T.npy", mm, chunk=128)
    del mm
    same(full, lambda f: np.load(tmp_path / f"mm_{f}.npy"), ("q", "count"))


def test_callback_order_and_progress() -> None:
    robot = sixr.Robot.ur5()
    T = poses(robot, 300, seed=4)
    seen: list[tuple[int, int]] = []
    reports: list[tuple[int, int]] = []
    stream.ik(
        robot,
        T,
        lambda a, b, sol: seen.append((a, b)) or None,
        chunk=64,
        progress=lambda done, total: reports.append((done, total)),
    )
    assert seen == [(s, min(300, s + 64)) for s in range(0, 300, 64)]
    assert reports[-1] == (300, 300) and all(t == 300 for _, t in reports)
    assert [d for d, _ in reports] == sorted(d for d, _ in reports)


@pytest.mark.parametrize("chunk", [5, 4096])
def test_ik_nearest_equals_the_in_memory_call(chunk: int, tmp_path: Path) -> None:
    robot = sixr.Robot.seed()
    T = poses(robot, 900, seed=5)
    ref = np.random.default_rng(6).uniform(-1, 1, (900, 6))
    for q_ref in (ref, ref[0]):
        out = np.empty((900, 6))
        s = stream.ik_nearest(robot, T, q_ref, out, chunk=chunk)
        expect = robot.ik_nearest(T, q_ref)
        assert np.array_equal(out, expect, equal_nan=True)
        assert s.solutions == int(np.isfinite(expect).all(-1).sum())
    stream.ik_nearest(
        robot, T, ref, tmp_path / "q.csv", chunk=chunk, criterion="time", vmax=np.ones(6)
    )
    back = np.loadtxt(tmp_path / "q.csv", delimiter=",")
    expect = robot.ik_nearest(T, ref, criterion="time", vmax=np.ones(6))
    assert np.array_equal(back, expect, equal_nan=True)


def test_sequential_nearest_over_a_chunk_boundary(tmp_path: Path) -> None:
    """A path longer than ik_nearest's own chunk: the stream rounds its chunk to that
    chunk, so the continuity reference restarts where the in-memory call's does."""
    robot = sixr.Robot.ur5()
    n = NEAREST_CHUNK + 3000
    t = np.linspace(0, 1, n)[:, None]
    q = np.hstack([np.sin(3 * t + k) for k in range(6)])  # a smooth joint path
    T = robot.fk(q)
    expect = robot.ik_nearest(T, q[0], sequential=True)
    out = tmp_path / "path.npy"
    stream.ik_nearest(robot, T, q[0], out, chunk=1000, sequential=True)
    assert np.array_equal(np.load(out), expect, equal_nan=True)
    assert np.abs(np.diff(expect, axis=0)).max() < 0.01  # it followed one branch


def test_fk_stream(tmp_path: Path) -> None:
    robot = sixr.Robot.puma560()
    q = np.random.default_rng(7).uniform(-3, 3, (333, 6))
    np.savetxt(tmp_path / "q.csv", q, delimiter=",", fmt="%.17g")
    stream.fk(robot, tmp_path / "q.csv", tmp_path / "T.npy", chunk=50)
    assert np.array_equal(np.load(tmp_path / "T.npy"), robot.fk(q))
    stream.fk(robot, q, tmp_path / "T.csv", chunk=50)
    back = np.loadtxt(tmp_path / "T.csv", delimiter=",").reshape(-1, 4, 4)
    assert np.array_equal(back, robot.fk(q))


def test_errors(tmp_path: Path) -> None:
    robot = sixr.Robot.ur5()
    T = poses(robot, 10)
    with pytest.raises(ValueError, match=r"out\['q'\]: expected shape \(10, 8, 6\), got \(10, 8\)"):
        stream.ik(robot, T, {"q": np.empty((10, 8))})
    with pytest.raises(ValueError, match=r"out\['count'\]: expected dtype int64, got float64"):
        stream.ik(robot, T, {"count": np.empty(10)})
    with pytest.raises(ValueError, match=r"unknown fields \['sol'\]"):
        stream.ik(robot, T, {"sol": np.empty(10)})
    with pytest.raises(ValueError, match=r"fields: unknown \['x'\]"):
        stream.ik(robot, T, tmp_path / "d", fields=("q", "x"))
    with pytest.raises(ValueError, match=r"chunk: expected a positive number of rows, got 0"):
        stream.ik(robot, T, tmp_path / "d", chunk=0)
    with pytest.raises(ValueError, match=r"poses: expected shape \(N, 4, 4\), got \(10, 3, 4\)"):
        stream.ik(robot, T[:, :3], tmp_path / "d")
    with pytest.raises(
        ValueError, match=r"q_ref: expected shape \(6,\) or \(10, 6\), got \(9, 6\)"
    ):
        stream.ik(robot, T, tmp_path / "d", q_ref=np.zeros((9, 6)))
    with pytest.raises(ValueError, match=r"expected a directory, a \.npz or a \.zarr path"):
        stream.ik(robot, T, tmp_path / "x.npy")
    np.save(tmp_path / "F.npy", np.asfortranarray(T))
    with pytest.raises(ValueError, match="Fortran-ordered"):
        stream.ik(robot, tmp_path / "F.npy", tmp_path / "d")

    def boom(start: int, stop: int, sol: Any) -> None:
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):  # the callback's error propagates
        stream.ik(robot, T, boom)


def test_failed_stream_leaves_no_npz(tmp_path: Path) -> None:
    robot = sixr.Robot.ur5()
    calls = {"n": 0}
    real = robot.ik

    class Flaky:
        def __getattr__(self, name: str) -> Any:
            return getattr(robot, name)

        def ik(self, *a: Any, **k: Any) -> Any:
            calls["n"] += 1
            if calls["n"] > 3:  # the first call sizes K; fail in the second chunk
                raise RuntimeError("interrupted")
            return real(*a, **k)

    with pytest.raises(RuntimeError, match="interrupted"):
        stream.ik(Flaky(), poses(robot, 100), tmp_path / "r.npz", chunk=40)  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []  # no .npz, no temporary directory


CHILD = """
import json, sys, numpy as np, sixr

def peak_rss():
    # VmHWM: this process's peak RSS (ru_maxrss would carry the forking parent's over
    # exec on Linux)
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmHWM"))

robot = sixr.Robot.ur5()
path, out, mode = sys.argv[1:4]
robot.ik(robot.fk(np.zeros((10, 6))))
before = peak_rss()
if mode == "stream":
    sixr.stream.ik(robot, path, out, chunk=8192, fields=("q", "count"))
else:
    sol = robot.ik(np.load(path))
print(json.dumps({"growth": peak_rss() - before}))
"""


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads VmHWM from /proc")
def test_memory_stays_bounded(tmp_path: Path) -> None:
    """Peak RSS growth of a child process: streaming 300k poses from .npy to .npy
    files stays near peak_bytes(8192, 8) (5.5 MB); the in-memory call needs the
    whole (N, 8, 6) result (115 MB for q alone)."""
    robot = sixr.Robot.ur5()
    n = 300_000
    q = np.random.default_rng(8).uniform(-3, 3, (n, 6))
    np.save(tmp_path / "T.npy", robot.fk(q))
    growth = {}
    for mode in ("stream", "memory"):
        r = subprocess.run(
            [sys.executable, "-c", CHILD, str(tmp_path / "T.npy"), str(tmp_path / "out"), mode],
            capture_output=True,
            text=True,
            check=True,
        )
        growth[mode] = json.loads(r.stdout)["growth"]
    assert growth["memory"] > 150e6
    assert growth["stream"] < 40e6 + stream.peak_bytes(8192, 8), growth
    assert np.array_equal(np.load(tmp_path / "out" / "count.npy"), robot.ik(robot.fk(q)).count)
