"""Joint limits of a trajectory and the report of checking them.

:class:`Limits` holds per-joint speed, acceleration and jerk limits; :func:`limit_lists`
resolves a ``Limits`` (or a :class:`sixr.Robot`) plus keyword overrides into the lists
the core takes; :func:`limit_report` turns the core's answer into a
:class:`LimitReport` of one :class:`KindReport` per kind. Used by
:meth:`sixr.traj.Trajectory.check` and :meth:`sixr.traj.Trajectory.scaled`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._validate import FloatArray
from ._inputs import as_float64

_KINDS = ("velocity", "acceleration", "jerk")
_LIMIT_NAMES = ("vmax", "amax", "jmax")
# A ratio up to this far above 1 counts as "at the limit" (rounding of the scaling).
_RATIO_TOL = 1e-9


@dataclass(frozen=True)
class Limits:
    """Per-joint limits; each is optional, ``inf`` means unlimited.

    Parameters
    ----------
    vmax : array-like, shape (n,) or scalar, optional
        Speed limits (rad/s), > 0.
    amax : array-like, shape (n,) or scalar, optional
        Acceleration limits (rad/s²), > 0.
    jmax : array-like, shape (n,) or scalar, optional
        Jerk limits (rad/s³), > 0.
    """

    vmax: npt.ArrayLike | None = None
    amax: npt.ArrayLike | None = None
    jmax: npt.ArrayLike | None = None

    @classmethod
    def from_robot(cls, robot: Any) -> Limits:
        """The speed and acceleration limits of a :class:`sixr.Robot` (or anything
        with ``vmax`` / ``amax`` attributes)."""
        return cls(vmax=getattr(robot, "vmax", None), amax=getattr(robot, "amax", None))


def limit_lists(
    limits: Limits | Any | None,
    vmax: npt.ArrayLike | None,
    amax: npt.ArrayLike | None,
    jmax: npt.ArrayLike | None,
    n: int,
) -> list[list[float] | None]:
    """Resolve a Limits / Robot plus keyword overrides into three per-joint lists."""
    base = (
        [None, None, None]
        if limits is None
        else [getattr(limits, name, None) for name in _LIMIT_NAMES]
    )
    given = [vmax, amax, jmax]
    out: list[list[float] | None] = []
    for name, b, g in zip(_LIMIT_NAMES, base, given, strict=True):
        x = g if g is not None else b
        if x is None:
            out.append(None)
            continue
        arr = as_float64(x, name)
        if arr.ndim == 0:
            arr = np.full(n, float(arr))
        if arr.shape != (n,):
            raise ValueError(
                f"{name}: expected {n} values (one per joint) or a scalar, got shape {arr.shape}"
            )
        if np.any(np.isnan(arr)) or np.any(arr <= 0):
            raise ValueError(f"{name}: limits must be > 0 (inf for none), got {arr}")
        out.append([float(v) for v in arr])
    return out


@dataclass(frozen=True)
class KindReport:
    """How one kind of limit is used.

    Attributes
    ----------
    kind : str
        ``"velocity"``, ``"acceleration"`` or ``"jerk"``.
    order : int
        Derivative order (1, 2, 3).
    ratio : float
        Worst ``peak / limit`` over the joints: > 1 is a violation, ``inf`` an
        unbounded value (a jump of the order below).
    joint : int
        The joint of the worst ratio.
    time : float
        When that joint's peak occurs (seconds).
    peak : float
        That joint's peak absolute value.
    limit : float
        That joint's limit.
    ratios : ndarray, shape (n,)
        ``peak / limit`` of every joint (0 where unlimited).
    """

    kind: str
    order: int
    ratio: float
    joint: int
    time: float
    peak: float
    limit: float
    ratios: FloatArray

    @property
    def ok(self) -> bool:
        """Whether every joint is within this limit (up to rounding, 1e-9)."""
        return self.ratio <= 1.0 + _RATIO_TOL


@dataclass(frozen=True)
class LimitReport:
    """The outcome of :meth:`Trajectory.check`: data, never an exception.

    Attributes
    ----------
    velocity, acceleration, jerk : KindReport or None
        One report per kind of limit that was given.
    factor : float
        Time-scaling factor of the shortest duration that respects the limits
        (``duration * factor``): > 1 the trajectory must slow down, < 1 it could be
        faster, 0 it does not move, ``inf`` no uniform scaling can help.
    """

    velocity: KindReport | None
    acceleration: KindReport | None
    jerk: KindReport | None
    factor: float

    @property
    def kinds(self) -> list[KindReport]:
        """The reports that are present."""
        return [k for k in (self.velocity, self.acceleration, self.jerk) if k is not None]

    @property
    def ok(self) -> bool:
        """Whether all given limits are respected."""
        return all(k.ok for k in self.kinds)

    @property
    def worst(self) -> KindReport | None:
        """The kind with the largest ratio (None if no limits were given)."""
        kinds = self.kinds
        return max(kinds, key=lambda k: k.ratio) if kinds else None

    def __str__(self) -> str:
        lines = []
        for k in self.kinds:
            flag = "ok" if k.ok else "VIOLATED"
            lines.append(
                f"{k.kind:>12}: {flag:8} worst ratio {k.ratio:.4g} (joint {k.joint}, "
                f"t = {k.time:.4g} s, |peak| {k.peak:.4g} vs limit {k.limit:.4g})"
            )
        lines.append(f"time-scaling factor to the limits: {self.factor:.6g}")
        return "\n".join(lines)


def limit_report(
    kinds: Sequence[tuple[int, float, int, float, float, float, Sequence[float]] | None],
    factor: float,
) -> LimitReport:
    """The :class:`LimitReport` of the core's ``check``: per kind (velocity,
    acceleration, jerk) ``None`` or ``(order, ratio, joint, time, peak, limit, ratios)``,
    and the time-scaling factor."""
    reports: list[KindReport | None] = []
    for k in kinds:
        if k is None:
            reports.append(None)
            continue
        order, ratio, joint, time, peak, limit, ratios = k
        reports.append(
            KindReport(_KINDS[order - 1], order, ratio, joint, time, peak, limit, np.array(ratios))
        )
    return LimitReport(reports[0], reports[1], reports[2], factor)
