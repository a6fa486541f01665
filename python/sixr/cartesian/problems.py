"""The diagnosis records of a Cartesian path: the paper's three problems and joint limits.

Every record has a location — ``s`` (first, last path parameter) and ``samples``
(first, last sample index, inclusive) — and the sizes a user needs to act on it.
Joint numbers are 0-based indices (``joint = 3`` is the fourth joint); the text of
:meth:`Problem.describe` counts from 1 like the paper (θ1 … θ6).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .._validate import FloatArray

if TYPE_CHECKING:
    from ..traj import Trajectory

__all__ = [
    "BranchProblem",
    "JointLimitStretch",
    "NearSingular",
    "PathStatus",
    "Problem",
    "Remedy",
    "Unreachable",
]


class PathStatus(enum.IntEnum):
    """Per-sample outcome (``CartesianResult.status``)."""

    OK = 0
    """Followed continuously, away from singular configurations."""
    NEAR_SINGULAR = 1
    """Inside a near-singular stretch (high joint rates, or a singular crossing)."""
    UNREACHABLE = 2
    """The pose has no IK solution at all."""
    OUTSIDE_LIMITS = 3
    """The pose has IK solutions, none inside the joint limits."""
    BRANCH_SWITCH = 4
    """The first sample after a break: the sequence continues on another branch."""


def _deg(x: float) -> str:
    return f"{np.degrees(x):.3g}°"


@dataclass(frozen=True)
class Problem:
    """Common fields of every record.

    Attributes
    ----------
    s : tuple of float
        First and last path parameter of the stretch.
    samples : tuple of int
        First and last sample index (inclusive) in the result's arrays.
    """

    kind: ClassVar[str] = "problem"
    s: tuple[float, float]
    samples: tuple[int, int]

    def describe(self, unit: str = "") -> str:
        """The record in words."""
        return f"{self.kind} at s = {self.s[0]:.6g} … {self.s[1]:.6g}"


@dataclass(frozen=True)
class Unreachable(Problem):
    """Problem 1: poses out of reach (no IK solution at all).

    Attributes
    ----------
    deviation : float
        Largest deviation over the stretch (length unit): the residual of the nearest
        reachable configuration (``robot.ik(..., approximate=True)``); NaN where the
        approximation found nothing.
    deviation_s : float
        Where that largest deviation is.
    deviations : ndarray, shape (n,)
        Deviation of every sample of the stretch.
    """

    kind: ClassVar[str] = "unreachable"
    deviation: float = float("nan")
    deviation_s: float = float("nan")
    deviations: FloatArray = field(default_factory=lambda: np.zeros(0))

    def describe(self, unit: str = "") -> str:
        n = self.samples[1] - self.samples[0] + 1
        return (
            f"out of reach for s = {self.s[0]:.6g} … {self.s[1]:.6g} ({n} samples): "
            f"up to {self.deviation:.4g} {unit} beyond the workspace "
            f"(at s = {self.deviation_s:.6g})"
        ).replace("  ", " ")


@dataclass(frozen=True)
class NearSingular(Problem):
    """Problem 2: high joint rates near a singular configuration.

    Attributes
    ----------
    joint : int
        The joint with the highest rate relative to its limit (or, without speed and
        limits, the highest rate per unit of tool travel).
    peak_rate : float
        Its peak ``|dq/ds|`` (rad per unit of ``s``).
    peak_s : float
        Where the peak is.
    rate_per_length : float
        ``peak_rate / path.length``: rad per length unit of combined tool travel.
    joint_speed : float or None
        Peak joint speed (rad/s) at the nominal tool ``speed`` (None without one).
    vmax : float or None
        The joint's speed limit (rad/s), if known.
    max_tool_speed : float or None
        The largest tool speed (length unit/s, combined length) at which the joint
        stays within ``vmax`` at the peak (None without ``vmax``).
    sigma_min : float
        Smallest singular value of the scaled Jacobian (linear rows divided by the
        robot's scale) over the stretch.
    joints : tuple of int
        The joints of the singular direction there (right singular vector components
        ≥ 0.3 of its largest), e.g. (3, 5) for a wrist singularity.
    crossing : bool
        The path passes through the singular set: the IK branch label changes along a
        continuous stretch.
    unresolved : bool
        The sequence could not be followed continuously here even at the finest
        sampling (a flip at the singularity, reported here instead of as a branch
        problem).
    remedy : Remedy or None
        For an unresolved flip right after a singular ``q_start`` (e.g. θ5 = 0 at the
        home pose, where θ4 and θ6 are free as long as their sum is kept; or a fold
        where its branch ends): a joint move at the start onto the configuration of
        the first pose the path continues from (``action == "reconfigure at
        start"``).
    """

    kind: ClassVar[str] = "near-singular"
    joint: int = 0
    peak_rate: float = 0.0
    peak_s: float = 0.0
    rate_per_length: float = 0.0
    joint_speed: float | None = None
    vmax: float | None = None
    max_tool_speed: float | None = None
    sigma_min: float = float("nan")
    joints: tuple[int, ...] = ()
    crossing: bool = False
    unresolved: bool = False
    remedy: Remedy | None = None

    def describe(self, unit: str = "") -> str:
        j = self.joint + 1
        parts = [
            f"near-singular for s = {self.s[0]:.6g} … {self.s[1]:.6g}: joint {j} peaks at "
            f"{self.rate_per_length:.4g} rad per {unit or 'length unit'} of tool travel "
            f"(at s = {self.peak_s:.6g})"
        ]
        if self.joint_speed is not None:
            lim = f" vs its limit {self.vmax:.4g} rad/s" if self.vmax is not None else ""
            parts.append(f"{self.joint_speed:.4g} rad/s at the nominal speed{lim}")
        if self.max_tool_speed is not None:
            parts.append(f"the tool must slow to {self.max_tool_speed:.4g} {unit}/s there")
        parts.append(f"σ_min of the scaled Jacobian {self.sigma_min:.3g}")
        if self.joints:
            parts.append(
                "singular direction in joints " + ", ".join(str(i + 1) for i in self.joints)
            )
        if self.crossing:
            parts.append("the path crosses the singular set")
        if self.unresolved:
            parts.append("not followable continuously even at the finest sampling (a flip)")
        if self.remedy is not None:
            parts.append("remedy: " + self.remedy.describe())
        return "; ".join(parts).replace("  ", " ")


@dataclass(frozen=True)
class Remedy:
    """How to get past a :class:`BranchProblem`.

    Attributes
    ----------
    action : str
        ``"move at start"``: some branch follows the whole path continuously; move
        there in joint space first (``move``), then follow the path from ``q_to``
        (``robot.cartesian_path(path, q_start=remedy.q_to)``). ``"split"``: no branch
        follows the whole path; follow it to ``s``, move in joint space to the other
        branch, continue from there. ``"reconfigure at start"``: ``q_start`` is a
        singular configuration and the path leaves its pose from another
        configuration (``q_to``, which reaches the first pose too): another member
        of a continuum through ``q_start``, or another branch where the start's own
        ends at a fold; move there first, then follow the path from ``q_to``.
    s : float
        Where the joint move happens (path parameter).
    q_from, q_to : ndarray, shape (6,)
        Joint vectors at the start and end of the move (both reach the pose at ``s``).
    move : Trajectory
        The joint-space move (a :func:`sixr.traj.quintic`, re-timed to the robot's
        limits when it has them).
    slot : int
        IK slot (branch) of ``q_to``.
    self_motion : bool
        The tool stays at the pose all along ``move`` (checked by FK): a self-motion
        on a continuum that is straight in joint space, e.g. θ4 and θ6 turned by
        opposite amounts at a spherical wrist's θ5 = 0. False for a move between
        branches, and for a curved continuum (a UR wrist's joints 2, 3, 4 and 6),
        where the joint-space move leaves the pose in between.
    """

    action: str
    s: float
    q_from: FloatArray
    q_to: FloatArray
    move: Trajectory
    slot: int
    self_motion: bool = False

    def describe(self) -> str:
        dq = np.abs(self.q_to - self.q_from)
        j = int(np.argmax(dq))
        if self.action == "move at start":
            what = "before starting, move in joint space to the branch that follows the whole path"
        elif self.action == "reconfigure at start":
            what = (
                "before starting, move in joint space to the configuration of the singular "
                "start pose from which the path continues"
                + (" (a self-motion: the tool stays still)" if self.self_motion else "")
            )
        else:
            what = f"split the path at s = {self.s:.6g} and move in joint space to the other branch"

        return (
            f"{what} (slot {self.slot}; largest joint change {_deg(float(dq[j]))} in joint "
            f"{j + 1}, {self.move.duration:.3g} s)"
        )


@dataclass(frozen=True)
class BranchProblem(Problem):
    """Problem 3: no continuous sequence: the path would have to switch branch.

    Attributes
    ----------
    slot_before, slot_after : int
        IK slots (branches) on both sides of the switch (for the general solver slots
        are not branches: only the joint values mean something).
    q_before, q_after : ndarray, shape (6,)
        The joint vectors on both sides.
    jump : float
        Largest joint change across the switch (rad), in joint ``joint``.
    joint : int
        The joint of that change.
    cause : str
        ``"joint limit"``: the followed branch continues, but outside the limits of
        ``limit_joint``; ``"discontinuity"``: no solution continues it at all.
    limit_joint : int or None
        The joint that would leave its range.
    remedy : Remedy or None
        What to do about it.
    """

    kind: ClassVar[str] = "branch"
    slot_before: int = -1
    slot_after: int = -1
    q_before: FloatArray = field(default_factory=lambda: np.zeros(6))
    q_after: FloatArray = field(default_factory=lambda: np.zeros(6))
    jump: float = 0.0
    joint: int = 0
    cause: str = "discontinuity"
    limit_joint: int | None = None
    remedy: Remedy | None = None

    def describe(self, unit: str = "") -> str:
        why = (
            f"joint {self.limit_joint + 1} would leave its limits"
            if self.cause == "joint limit" and self.limit_joint is not None
            else "no IK solution continues the branch"
        )
        text = (
            f"branch switch needed at s = {self.s[0]:.6g} … {self.s[1]:.6g} ({why}): slot "
            f"{self.slot_before} → {self.slot_after}, joint {self.joint + 1} jumps by "
            f"{_deg(self.jump)}"
        )
        if self.remedy is not None:
            text += "; remedy: " + self.remedy.describe()
        return text


@dataclass(frozen=True)
class JointLimitStretch(Problem):
    """Problem 4: poses whose IK solutions all lie outside the joint limits.

    Attributes
    ----------
    joints : tuple of int
        The joints outside their limits in the solution that continues the followed
        branch (or the least violating one).
    excess : float
        Largest distance beyond a limit over the stretch (rad).
    joint : int
        The joint of that excess.
    limit : float
        The limit it passes (rad).
    """

    kind: ClassVar[str] = "joint limit"
    joints: tuple[int, ...] = ()
    excess: float = 0.0
    joint: int = 0
    limit: float = 0.0

    def describe(self, unit: str = "") -> str:
        n = self.samples[1] - self.samples[0] + 1
        js = ", ".join(str(j + 1) for j in self.joints)
        return (
            f"outside the joint limits for s = {self.s[0]:.6g} … {self.s[1]:.6g} ({n} samples): "
            f"joints {js}; joint {self.joint + 1} passes its limit {_deg(self.limit)} by "
            f"up to {_deg(self.excess)}"
        )
