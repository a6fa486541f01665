"""Cartesian paths: lines and via poses, a global branch choice over every IK solution,
the paper's three path problems, and time-optimal re-timing.

>>> import numpy as np, sixr
>>> robot = sixr.Robot.seed()
>>> q0 = np.radians([10, 20, 30, 40, 50, 60])
>>> T0 = robot.fk(q0)
>>> T1 = T0.copy(); T1[:3, 3] += [0.0, 150.0, -50.0]          # 158 mm straight line
>>> res = robot.cartesian_path([T0, T1], q_start=q0)
>>> res.ok, res.q.shape[1], bool(np.allclose(res.q[0], q0))
(True, 6, True)

Modules: :mod:`.geometry` (:class:`CartesianPath`: segments, slerp, blends, sampling
by tolerances), :mod:`.follow` (the planner: batch IK, the Rust graph search,
adaptive refinement), :mod:`.problems` and :mod:`.diagnosis` (the records),
:mod:`.retime` (TOPP-RA), :mod:`.result` (:class:`CartesianResult`). The numpy
reference is :mod:`sixr.reference.cartesian`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .diagnosis import diagnose
from .follow import follow_samples
from .geometry import CartesianPath
from .problems import (
    BranchProblem,
    JointLimitStretch,
    NearSingular,
    PathStatus,
    Problem,
    Remedy,
    Unreachable,
)
from .result import CartesianResult
from .retime import Slowdown, TimedPath, retime
from .samples import joint_rates
from .settings import Settings, make_settings

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = [
    "BranchProblem",
    "CartesianPath",
    "CartesianResult",
    "JointLimitStretch",
    "NearSingular",
    "PathStatus",
    "Problem",
    "Remedy",
    "Settings",
    "Slowdown",
    "TimedPath",
    "Unreachable",
    "joint_rates",
    "plan",
    "retime",
]


def plan(
    robot: Robot,
    poses: npt.ArrayLike | CartesianPath,
    q_start: npt.ArrayLike | None = None,
    *,
    blend: npt.ArrayLike = 0.0,
    max_step: float | None = None,
    max_rot_step: float | None = None,
    tolerance: float | None = None,
    weights: npt.ArrayLike | None = None,
    solver: str = "auto",
    speed: float | None = None,
    continuity: float = 0.3,
    floor: float = 1e-5,
    max_rounds: int = 48,
    rate_threshold: float = 20.0,
    singular_sigma: float = 1e-2,
) -> CartesianResult:
    """Follow a Cartesian path with the arm; the implementation of
    :meth:`sixr.Robot.cartesian_path` (see there for the parameters)."""
    if isinstance(poses, CartesianPath):
        path = poses
        if np.any(np.asarray(blend) != 0):
            raise ValueError("blend: give blends when building the CartesianPath, not here")
    else:
        path = CartesianPath(poses, rotation_length=robot.scale, blend=blend)
    if solver not in ("auto", "spherical", "parallel", "general"):
        raise ValueError(
            f"solver: expected 'auto', 'spherical', 'parallel' or 'general', got {solver!r}"
        )
    cfg = make_settings(
        robot,
        max_step=max_step,
        max_rot_step=max_rot_step,
        tolerance=tolerance,
        continuity=continuity,
        floor=floor,
        max_rounds=max_rounds,
        rate_threshold=rate_threshold,
        speed=speed,
        weights=weights,
        solver=solver,
        singular_sigma=singular_sigma,
    )
    smp, fol, planner = follow_samples(robot, path, q_start, cfg)
    if cfg.speed is not None and robot.vmax is not None and len(smp) > 1:
        limited = planner.search(smp, speed_limited=True)
        if limited.breaks <= fol.breaks and limited.slot.tolist() != fol.slot.tolist():
            planner.notes.append(
                "a branch sequence within the joint speed limits at the nominal speed was "
                "chosen over the one with the least joint motion"
            )
        if limited.breaks <= fol.breaks:
            fol = limited
    if fol.truncated:
        planner.notes.append(
            "the search held more states in one sample than its cap (1024) and dropped "
            "the dearest: the sequence may not be the cheapest"
        )
    problems, status = diagnose(planner, smp, fol)
    return CartesianResult(
        q=fol.q,
        s=smp.s,
        poses=smp.T,
        slot=fol.slot,
        status=status,
        gap=fol.gap,
        rates=planner.rates(smp, fol),
        cost=float(fol.cost),
        problems=tuple(problems),
        path=path,
        robot=robot,
        solver=cfg.solver,
        speed=cfg.speed,
        notes=tuple(planner.notes),
        stats={
            "ik_calls": planner.ik_calls,
            "rounds": planner.rounds,
            "initial_samples": planner.initial_samples,
            "peak_states": fol.peak_states,
        },
    )
