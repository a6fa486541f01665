"""sixr.dask: lazy FK / IK / nearest IK on chunked dask arrays — one task per block,
the robot one graph key, results bit for bit the in-memory call's, on the local
scheduler and on a distributed LocalCluster of two worker processes."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import dask
import dask.array as da
import numpy as np
import pytest
from dask.core import get_dependencies
from distributed import Client, LocalCluster

import sixr
import sixr.dask as sd
from sixr.testing import random_general_arm, random_rigid


def framed_robot() -> sixr.Robot:
    """A general arm with base and tool (their bits must survive the trip to workers)."""
    rng = np.random.default_rng(1)
    spec = random_general_arm(rng, offsets=True, base_tool=True).spec()
    spec.update(base=random_rigid(rng, 1.0), tool=random_rigid(rng, 0.3))
    return sixr.Robot.from_dh(**spec)


def poses(robot: sixr.Robot, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    T = robot.fk(rng.uniform(-np.pi, np.pi, (n, 6)))
    T[::13, :3, 3] *= 40.0  # unreachable rows
    return T


def same(a: sixr.IKSolutions, b: sixr.IKSolutions) -> None:
    assert a.solver == b.solver
    for f in sd.ARRAY_FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        assert x.dtype == y.dtype and x.shape == y.shape, f
        assert np.array_equal(x, y, equal_nan=True), f


@pytest.fixture
def client(dask_cluster: LocalCluster) -> Iterator[Client]:
    with Client(dask_cluster) as c:
        yield c


def test_graph_has_one_robot_key_and_one_task_per_block(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[int] = []
    block = sd._ik_block

    def counted(*args: object, **kwargs: object) -> tuple[object, ...]:
        calls.append(1)
        return block(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(sd, "_ik_block", counted)
    robot = sixr.Robot.ur5()
    T = da.from_array(poses(robot, 1000), chunks=(130, 4, 4))
    sol = sd.ik(robot, T)
    graph = dict(sol.q.__dask_graph__())
    robots = [k for k in graph if isinstance(k, str) and k.startswith("sixr-robot-")]
    assert len(robots) == 1
    # the tasks that use the robot: one per block, each a call of the block function
    users = [k for k in graph if robots[0] in get_dependencies(graph, k)]
    assert len(users) == T.numblocks[0] == 8
    assert all(isinstance(k, tuple) and k[0].startswith("counted-") for k in users)
    # several fields computed together share the IK tasks: one IK call per block
    q, count = dask.compute(sol.q, sol.count, scheduler="sync")
    assert len(calls) == 8
    assert np.array_equal(q, robot.ik(T.compute()).q, equal_nan=True) and count.shape == (1000,)


@pytest.mark.parametrize("name", ["ur5", "seed", "framed"])
def test_ik_local_scheduler_equals_in_memory(name: str) -> None:
    robot = framed_robot() if name == "framed" else sixr.Robot.builtin(name)
    T = poses(robot, 400 if name != "framed" else 40)
    dT = da.from_array(T, chunks=(37, 4, 4))
    same(sd.ik(robot, dT).compute(scheduler="threads"), robot.ik(T))
    ref = np.random.default_rng(2).uniform(-1, 1, (T.shape[0], 6))
    same(sd.ik(robot, dT, q_ref=ref).compute(scheduler="sync"), robot.ik(T, q_ref=ref))
    near = sd.ik_nearest(robot, dT, ref[0]).compute(scheduler="sync")
    assert np.array_equal(near, robot.ik_nearest(T, ref[0]), equal_nan=True)
    q = np.random.default_rng(3).uniform(-3, 3, (300, 6))
    assert np.array_equal(sd.fk(robot, da.from_array(q, chunks=(64, 6))).compute(), robot.fk(q))


def test_distributed_cluster_bit_for_bit(client: Client, tmp_path: Path) -> None:
    """Two worker processes: IK (closed form, and general with base and tool), nearest
    IK with per-pose references, FK; and files read and written by the workers."""
    assert len(client.scheduler_info()["workers"]) == 2
    ur5 = sixr.Robot.ur5()
    T = poses(ur5, 3000)
    dT = da.from_array(T, chunks=(500, 4, 4))
    same(sd.ik(ur5, dT).compute(), ur5.ik(T))
    framed = framed_robot()
    Tg = poses(framed, 24, seed=4)
    same(sd.ik(framed, da.from_array(Tg, chunks=(5, 4, 4))).compute(), framed.ik(Tg))
    ref = np.random.default_rng(5).uniform(-1, 1, (3000, 6))
    got = sd.ik_nearest(ur5, dT, da.from_array(ref, chunks=(700, 6))).compute()
    assert np.array_equal(got, ur5.ik_nearest(T, ref), equal_nan=True)
    q = np.random.default_rng(6).uniform(-3, 3, (2000, 6))
    assert np.array_equal(sd.fk(framed, da.from_array(q, chunks=(300, 6))).compute(), framed.fk(q))
    # workers read the input file and write the outputs
    np.save(tmp_path / "T.npy", T)
    sol = sd.ik(ur5, sd.from_npy(tmp_path / "T.npy", chunk=600))
    sd.to_npy(sol.arrays(), tmp_path / "out")
    full = ur5.ik(T)
    for f in sd.ARRAY_FIELDS:
        assert np.array_equal(
            np.load(tmp_path / "out" / f"{f}.npy"), getattr(full, f), equal_nan=True
        )
    pids = set(client.run(lambda: __import__("os").getpid()).values())
    assert len(pids) == 2


def test_errors() -> None:
    robot = sixr.Robot.ur5()
    with pytest.raises(
        ValueError, match=r"T: expected a dask array of shape \(N, 4, 4\), got \(10, 16\)"
    ):
        sd.ik(robot, da.zeros((10, 16)))
    with pytest.raises(
        ValueError, match=r"q_ref: expected shape \(6,\) or \(10, 6\), got \(9, 6\)"
    ):
        sd.ik(robot, da.zeros((10, 4, 4)), q_ref=np.zeros((9, 6)))
    with pytest.raises(ValueError, match=r"q: expected a dask array of shape \(N, 6\)"):
        sd.fk(robot, da.zeros((10, 5)))
    with pytest.raises(ValueError, match="q_ref: expected shape"):
        sd.ik_nearest(robot, da.zeros((10, 4, 4)), None)
