"""The Cartesian planner's parameters: :class:`Settings` and their validation
(:func:`make_settings`, the robot's defaults and the errors that name the argument)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .._validate import as_six

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["BOUND_CAP", "Settings", "make_settings"]

#: Largest continuity bound (rad): the nearest 2π-equivalent is unique below π.
BOUND_CAP = 3.0


@dataclass(frozen=True)
class Settings:
    """Sampling, continuity and diagnosis parameters (see
    :meth:`sixr.Robot.cartesian_path` for each)."""

    max_step: float
    max_rot_step: float
    tolerance: float
    continuity: float
    floor: float
    boundary_floor: float
    max_rounds: int
    rate_threshold: float
    speed: float | None
    weights: tuple[float, ...]
    solver: str
    singular_sigma: float


def make_settings(
    robot: Robot,
    *,
    max_step: float | None,
    max_rot_step: float | None,
    tolerance: float | None,
    continuity: float,
    floor: float,
    max_rounds: int,
    rate_threshold: float,
    speed: float | None,
    weights: npt.ArrayLike | None,
    solver: str,
    singular_sigma: float,
) -> Settings:
    """Validated :class:`Settings` with the robot's defaults."""
    L = robot.scale

    def positive(x: float, name: str) -> float:
        v = float(x)
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name}: expected a number > 0, got {x!r}")
        return v

    ms = positive(0.01 * L if max_step is None else max_step, "max_step")
    mr = positive(0.01 if max_rot_step is None else max_rot_step, "max_rot_step")
    tol = positive(1e-4 * L if tolerance is None else tolerance, "tolerance")
    beta = positive(continuity, "continuity")
    if beta >= BOUND_CAP:
        raise ValueError(f"continuity: expected a bound below {BOUND_CAP} rad, got {continuity!r}")
    fl = positive(floor, "floor")
    thr = positive(rate_threshold, "rate_threshold")
    sig = positive(singular_sigma, "singular_sigma")
    sp = None if speed is None else positive(speed, "speed")
    if int(max_rounds) < 0:
        raise ValueError(f"max_rounds: expected an integer ≥ 0, got {max_rounds!r}")
    w = tuple(as_six(weights, "weights", 1.0))
    if any(not (np.isfinite(x) and x >= 0) for x in w):
        raise ValueError(f"weights: expected 6 finite values ≥ 0, got {w}")
    name = robot.solver if solver == "auto" else solver
    return Settings(
        max_step=ms,
        max_rot_step=mr,
        tolerance=tol,
        continuity=beta,
        floor=fl,
        boundary_floor=max(fl, 1e-3),
        max_rounds=int(max_rounds),
        rate_threshold=thr,
        speed=sp,
        weights=w,
        solver=name,
        singular_sigma=sig,
    )
