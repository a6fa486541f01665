"""Cartesian section of ``benches/compare_builds.py``: digests of planner results.

Every array, record and note of ``Robot.cartesian_path`` results and of their
re-timings, over: the benchmark line of the seed robot (10,001 and 1,001 samples, with
and without ``q_start``), three tool speeds on a robot with limits, the paper's three
path problems, lines through and beside the seed robot's wrist singularity, branch
cases at joint-4 limits, random lines and via paths on every built-in arm, and the
general solver on a random general arm. Used to show that a change leaves the
planner's results bit-identical (``dump`` on both builds, then ``compare``).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from typing import Any

import numpy as np

import sixr
from sixr.testing import random_general_arm

Digest = Callable[[object], str]


def _record(p: Any, digest: Digest) -> dict[str, Any]:
    """A problem record (a frozen dataclass, possibly nested) as digests and reprs."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(p):
        v = getattr(p, f.name)
        if isinstance(v, np.ndarray):
            out[f.name] = digest(v)
        elif dataclasses.is_dataclass(v) and not isinstance(v, type):
            out[f.name] = _record(v, digest)
        else:
            out[f.name] = repr(v)
    return out


def _put(out: dict[str, str], key: str, res: Any, digest: Digest, retime: bool) -> None:
    for name in ("q", "s", "poses", "slot", "status", "gap", "rates"):
        out[f"{key}.{name}"] = digest(getattr(res, name))
    out[f"{key}.cost"] = repr(res.cost)
    out[f"{key}.ok"] = repr(res.ok)
    problems = [_record(p, digest) for p in res.problems]
    out[f"{key}.problems"] = json.dumps(problems, sort_keys=True)
    out[f"{key}.notes"] = repr(res.notes)
    out[f"{key}.stats"] = repr(sorted(res.stats.items()))
    if retime and res.breaks == 0 and np.all(np.isfinite(res.q)):
        for grid, stages in (("default", 2000), ("fine", None)):
            tp = res.retime(vmax=np.full(6, 2.0), amax=np.full(6, 8.0), max_stages=stages)
            smp = tp.sample(np.linspace(0.0, tp.duration, 501))
            for name in ("q", "qd", "qdd"):
                out[f"{key}.retime.{grid}.{name}"] = digest(getattr(smp, name))
            out[f"{key}.retime.{grid}.duration"] = repr(tp.duration)
            out[f"{key}.retime.{grid}.correction"] = repr(tp.correction)


def _run(
    out: dict[str, str], key: str, robot: sixr.Robot, T: np.ndarray, digest: Digest, **kw: Any
) -> None:
    try:
        res = robot.cartesian_path(T, **kw)
    except (ValueError, RuntimeError) as e:
        out[f"{key}.error"] = f"{type(e).__name__}: {e}"
        return
    _put(out, key, res, digest, retime=False)


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def cartesian_digests(out: dict[str, str], digest: Digest, quick: bool) -> None:
    """Add the planner's digests to ``out`` (keys ``cartesian.*``)."""
    seed = sixr.Robot.seed()
    q0 = np.radians((10.0, 20.0, 40.0, 30.0, 50.0, 20.0))
    t0 = seed.fk(q0)
    t1 = t0.copy()
    t1[:3, 3] += (0.0, 0.0, -150.0)
    line = np.stack([t0, t1])
    for n in (1001,) if quick else (10001, 1001):
        res = seed.cartesian_path(line, q_start=q0, max_step=150.0 / (n - 1))
        _put(out, f"cartesian.bench{n}", res, digest, retime=True)
        res = seed.cartesian_path(line, max_step=150.0 / (n - 1))
        _put(out, f"cartesian.bench{n}.free", res, digest, retime=False)
    limited = sixr.Robot.from_dh(
        **{**seed.spec(), "vmax": np.full(6, 1.0), "amax": np.full(6, 20.0)}
    )
    for speed in (5.0, 20.0, 200.0):
        res = limited.cartesian_path(line, q_start=q0, speed=speed)
        _put(out, f"cartesian.speed{speed}", res, digest, retime=False)
    # The paper's three problems (the demo's lines).
    down = np.diag([1.0, -1.0, -1.0])
    a, b = np.eye(4), np.eye(4)
    a[:3, :3] = b[:3, :3] = down
    a[:3, 3], b[:3, 3] = (300.0, 0.0, 186.5), (700.0, 0.0, 186.5)
    ts = seed.fk(np.array([0.3, 0.2, 0.5, 0.4, 0.0, 0.1]))
    c, d, e, f = ts.copy(), ts.copy(), ts.copy(), ts.copy()
    c[:3, 3] += (-1.0, 0.0, -40.0)
    d[:3, 3] += (-1.0, 0.0, 40.0)
    e[:3, 3] += (10.0, 0.0, -40.0)
    f[:3, 3] += (10.0, 0.0, 40.0)
    _run(out, "cartesian.paper1", seed, np.stack([a, b]), digest)
    _run(
        out, "cartesian.paper2", seed, np.stack([c, d]), digest, q_start=seed.ik(c).q[4], speed=50.0
    )
    _run(out, "cartesian.paper3", seed, np.stack([e, f]), digest, q_start=seed.ik(e).q[4])
    _run(out, "cartesian.paper3.free", seed, np.stack([e, f]), digest)
    # Lines through and beside the wrist singularity, several offsets and azimuths.
    for off in (0.0, 1e-3, 1.0) if quick else (0.0, 1e-3, 0.1, 1.0, 3.0):
        for az in (0.0, 37.0, 90.0):
            side = off * np.array([np.cos(np.radians(az)), np.sin(np.radians(az)), 0.0])
            T = np.stack([ts.copy(), ts.copy()])
            T[0, :3, 3] += np.array([0.0, 0.0, -40.0]) + side
            T[1, :3, 3] += np.array([0.0, 0.0, 40.0]) + side
            qs = seed.ik(T[0]).q[4]
            start = qs if np.all(np.isfinite(qs)) else None
            _run(out, f"cartesian.wrist{off}.{az}", seed, T, digest, q_start=start)
            _run(out, f"cartesian.wrist{off}.{az}.free", seed, T, digest)
            _run(out, f"cartesian.wrist{off}.{az}.limited", limited, T, digest, speed=30.0)
    # Branch choice against joint-4 limits.
    for lo4, hi4 in ((-120, 100), (-120, 120), (-60, 95)):
        lo, hi = seed.lower.copy(), seed.upper.copy()
        lo[3], hi[3] = np.radians(lo4), np.radians(hi4)
        arm = sixr.Robot.from_dh(**{**seed.spec(), "lower": lo, "upper": hi})
        qb = np.radians([10.0, 20.0, 40.0, 80.0, 50.0, 0.0])
        tb0 = arm.fk(qb)
        tb1 = tb0.copy()
        tb1[:3, 3] += (0.0, 0.0, -150.0)
        _run(out, f"cartesian.branch{lo4}.{hi4}", arm, np.stack([tb0, tb1]), digest, q_start=qb)
        _run(out, f"cartesian.branch{lo4}.{hi4}.free", arm, np.stack([tb0, tb1]), digest)
    # Random lines and via paths on every built-in arm.
    rng = np.random.default_rng(7)
    for name in sixr.BUILTIN_MODELS:
        robot = sixr.Robot.builtin(name)
        for i in range(3 if quick else 12):
            q = rng.uniform(np.maximum(robot.lower, -2), np.minimum(robot.upper, 2))
            ta = robot.fk(q)
            tb = ta.copy()
            tb[:3, 3] += rng.normal(0, 0.3 * robot.scale, 3)
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            tb[:3, :3] = ta[:3, :3] @ _rotation(axis, float(rng.uniform(0, 1.2)))
            pair = np.stack([ta, tb])
            _run(out, f"cartesian.{name}.rand{i}", robot, pair, digest, q_start=q)
            _run(out, f"cartesian.{name}.rand{i}.free", robot, pair, digest)
            if i % 4 == 0:
                tc = tb.copy()
                tc[:3, 3] += rng.normal(0, 0.2 * robot.scale, 3)
                via = np.stack([ta, tb, tc])
                _run(
                    out,
                    f"cartesian.{name}.via{i}",
                    robot,
                    via,
                    digest,
                    q_start=q,
                    blend=0.05 * robot.scale,
                )
    # The general solver on a random general arm.
    arm = random_general_arm(np.random.default_rng(1), offsets=True, base_tool=True)
    tg0 = arm.fk(q0)
    tg1 = tg0.copy()
    tg1[:3, 3] += 0.054 * arm.scale * np.array([0.0, 0.0, -1.0])
    steps = 60 if quick else 300
    _run(
        out,
        "cartesian.general",
        arm,
        np.stack([tg0, tg1]),
        digest,
        q_start=q0,
        max_step=0.054 * arm.scale / steps,
    )
