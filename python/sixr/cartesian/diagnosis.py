"""From the followed samples to the diagnosis records and per-sample status.

Inputs are the planner's final samples and chosen sequence (:mod:`.follow`); the
records are the dataclasses of :mod:`.problems`. Rules:

* **unreachable**: samples without any IK solution; the size is the approximate
  IK's deviation (computed by the planner);
* **joint limit**: samples whose solutions all lie outside the limits; the joints
  and the excess come from the solution nearest to the followed branch;
* **branch**: a break between two samples that both have solutions. Cause "joint
  limit" when some solution continues the branch within the continuity bound but
  outside the limits, else "discontinuity". If the scaled Jacobian is nearly singular
  on either side (σ_min below ``singular_sigma``) the break is a flip at a
  singularity and is reported as an unresolved near-singular stretch instead. The
  remedy: when a sequence without this break exists from another start branch, a
  joint move at the start onto it; else a joint move at the break (the split point).
  A flip right after a singular first sample pinned by ``q_start`` (an arm at its
  home pose with θ5 = 0: the free joints of the continuum are not where the path
  continues; or its branch ends there at a fold) gets a joint move at the start as
  its remedy, onto the configuration of the start pose next to the second sample;
* **near-singular**: samples where a joint's rate per unit of tool travel exceeds
  ``rate_threshold / L`` (or, with a tool ``speed`` and joint speed limits, where the
  joint speed at that speed exceeds its limit), where the IK branch label changes
  along a continuous stretch (the path crosses a singular set: branches meet only
  there), or where the chosen solution is flagged singular by the IK.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .. import traj
from .._validate import FloatArray
from .follow import _Planner, _runs
from .problems import (
    BranchProblem,
    JointLimitStretch,
    NearSingular,
    PathStatus,
    Problem,
    Remedy,
    Unreachable,
)
from .samples import Samples, Search

if TYPE_CHECKING:
    from ..robot import Robot

TAU = 2.0 * np.pi


def scaled_sigma(robot: Robot, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Smallest singular value of the scaled Jacobian (linear rows / robot.scale) and
    its right singular vector, for joint vectors ``q`` (n, 6)."""
    if q.shape[0] == 0:
        return np.zeros(0), np.zeros((0, 6))
    J = robot.jacobian(np.ascontiguousarray(q))
    J[:, :3] /= robot.scale
    _, sv, Vt = np.linalg.svd(J)
    return sv[:, -1], Vt[:, -1, :]


def _singular_joints(v: FloatArray) -> tuple[int, ...]:
    a = np.abs(v)
    return tuple(int(j) for j in np.flatnonzero(a >= 0.3 * a.max()))


def _excess(q: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Per joint: distance of the nearest 2π-equivalent of ``q`` from ``[lo, hi]``."""
    out = np.zeros_like(q)
    for j in range(q.shape[-1]):
        if not (np.isfinite(lo[j]) or np.isfinite(hi[j])):
            continue
        cands = q[..., j, None] + TAU * np.arange(-3, 4)
        d = np.maximum(lo[j] - cands, 0) + np.maximum(cands - hi[j], 0)
        out[..., j] = d.min(-1)
    return out


class _Diagnosis:
    def __init__(self, planner: _Planner, smp: Samples, fol: Search) -> None:
        self.p = planner
        self.robot = planner.robot
        self.smp = smp
        self.fol = fol
        self.m = len(smp)
        self.status = np.zeros(self.m, np.uint8)
        self.problems: list[Problem] = []
        # Samples inside an unresolved flip record (breaks at a singularity).
        self.flipped = np.zeros(self.m, bool)

    def loc(self, a: int, b: int) -> tuple[tuple[float, float], tuple[int, int]]:
        return (float(self.smp.s[a]), float(self.smp.s[b])), (int(a), int(b))

    # ---------------------------------------------------------------- problem 1
    def unreachable(self) -> None:
        for a, b in _runs(self.smp.count == 0):
            dev = self.smp.deviation[a : b + 1]
            k = int(np.nanargmax(dev)) if np.any(np.isfinite(dev)) else 0
            s, idx = self.loc(a, b)
            self.problems.append(
                Unreachable(
                    s,
                    idx,
                    deviation=float(dev[k]) if np.isfinite(dev[k]) else float("nan"),
                    deviation_s=float(self.smp.s[a + k]),
                    deviations=dev.copy(),
                )
            )
            self.status[a : b + 1] = PathStatus.UNREACHABLE

    # ---------------------------------------------------------------- problem 4
    def limits(self) -> None:
        fol, smp = self.fol, self.smp
        lo, hi = self.robot.lower, self.robot.upper
        mask = (smp.count > 0) & (fol.slot < 0)
        w = np.asarray(self.p.cfg.weights)
        for a, b in _runs(mask):
            near = fol.q[a - 1] if a > 0 and fol.slot[a - 1] >= 0 else None
            if near is None and b + 1 < self.m and fol.slot[b + 1] >= 0:
                near = fol.q[b + 1]
            best_ex = np.zeros(6)
            joints: set[int] = set()
            for k in range(a, b + 1):
                slots = np.flatnonzero(smp.valid[k])
                ex = _excess(smp.q[k, slots], lo, hi)  # (n, 6)
                if near is not None:
                    d = np.angle(np.exp(1j * (smp.q[k, slots] - near)))
                    pick = int(np.argmin(np.sqrt(((w * d) ** 2).sum(-1))))
                else:
                    pick = int(np.argmin(ex.sum(-1)))
                e = ex[pick]
                joints.update(int(j) for j in np.flatnonzero(e > 0))
                best_ex = np.maximum(best_ex, e)
            j = int(np.argmax(best_ex))
            qk = smp.q[a, np.flatnonzero(smp.valid[a])[0], j]
            cands = qk + TAU * np.arange(-3, 4)
            limit = (
                float(hi[j])
                if np.min(np.abs(cands - hi[j])) < np.min(np.abs(cands - lo[j]))
                else float(lo[j])
            )
            s, idx = self.loc(a, b)
            self.problems.append(
                JointLimitStretch(
                    s,
                    idx,
                    joints=tuple(sorted(joints)),
                    excess=float(best_ex[j]),
                    joint=j,
                    limit=limit,
                )
            )
            self.status[a : b + 1] = PathStatus.OUTSIDE_LIMITS

    # ------------------------------------------------------------ problems 2, 3
    def remedy_for(self, g: int, free: Search | None) -> Remedy:
        fol, smp, robot = self.fol, self.smp, self.robot
        if free is not None and free.jumps < fol.jumps and self.p.q_start is not None:
            q_from = self.p.q_start.copy()
            q_to = free.q[0].copy()
            return Remedy(
                "move at start", 0.0, q_from, q_to, self.move(q_from, q_to), int(free.slot[0])
            )
        qa, qb = fol.q[g], fol.q[g + 1]
        bound = self.p.bound(smp)[g]
        best: tuple[FloatArray, float, int] | None = None
        for cand in np.flatnonzero(smp.valid[g] & smp.within[g]):
            v = smp.q[g, cand]
            v = v + TAU * np.round((qb - v) / TAU)
            d = np.abs(v - qb)
            inside = np.all((v >= robot.lower - 1e-12) & (v <= robot.upper + 1e-12))
            if np.all(d <= bound) and inside and (best is None or d.max() < best[1]):
                best = (v, float(d.max()), int(cand))
        if best is not None:
            q_to, slot, s = best[0], int(best[2]), float(smp.s[g])
        else:
            q_to, slot, s = qb.copy(), int(fol.slot[g + 1]), float(smp.s[g + 1])
        return Remedy("split", s, qa.copy(), q_to, self.move(qa, q_to), slot)

    def start_reconfiguration(self) -> Remedy | None:
        """Where ``q_start`` is a singular configuration (flagged by the IK) and the
        path leaves its pose from another configuration (another member of a
        continuum through it, or another branch where its own ends at a fold): that
        configuration (IK of the first pose with the second sample as the reference,
        the solution nearest to it, within the continuity bound of the first step),
        as a joint move at the start; ``self_motion`` when the tool stays at the
        first pose all along the move (FK at 17 points within 1e-9·L). None when the
        first sample is not pinned, not singular, or nothing continues the path."""
        fol, smp, p = self.fol, self.smp, self.p
        if p.q_start is None or self.m < 2 or fol.slot[0] < 0 or fol.slot[1] < 0:
            return None
        if not smp.singular[0, fol.slot[0]]:
            return None
        nxt = fol.q[1]
        sol = p.ik(smp.T[:1], np.ascontiguousarray(nxt[None, :]))
        best: tuple[FloatArray, float, int] | None = None
        for cand in np.flatnonzero(sol.valid[0] & sol.within_limits[0]):
            v = sol.q[0, cand]
            v = v + TAU * np.round((nxt - v) / TAU)
            d = float(np.abs(v - nxt).max())
            if best is None or d < best[1]:
                best = (v, d, int(cand))
        if best is None or np.any(np.abs(best[0] - nxt) > p.bound(smp)[0]):
            return None
        q_from = p.q_start.copy()
        q_to = best[0] + TAU * np.round((q_from - best[0]) / TAU)
        q_to = np.where((q_to >= self.robot.lower) & (q_to <= self.robot.upper), q_to, best[0])
        move = self.move(q_from, q_to)
        F = self.robot.fk(move.sample(np.linspace(0.0, move.duration, 17)).q)
        off = np.abs(F[:, :3, :3] - smp.T[0, :3, :3]).max() * self.robot.scale
        off = max(off, float(np.abs(F[:, :3, 3] - smp.T[0, :3, 3]).max()))
        still = bool(off <= 1e-9 * self.robot.scale)
        return Remedy("reconfigure at start", 0.0, q_from, q_to, move, best[2], self_motion=still)

    def move(self, q0: FloatArray, q1: FloatArray) -> traj.Trajectory:
        tr = traj.quintic(q0, q1, 1.0)
        vmax, amax = self.robot.vmax, self.robot.amax
        if np.allclose(q0, q1, atol=0.0, rtol=0.0) or (vmax is None and amax is None):
            return tr
        return tr.scaled(vmax=vmax, amax=amax)

    def breaks(self) -> None:
        fol, smp, robot = self.fol, self.smp, self.robot
        gaps = np.flatnonzero(fol.gap == 1)
        if gaps.size == 0:
            return
        free = None
        if self.p.q_start is not None:
            free = self.p.search(smp, start=False)
        both = np.unique(np.concatenate([gaps, gaps + 1]))
        sig, vec = scaled_sigma(robot, fol.q[both])
        sig_of = dict(zip(both.tolist(), sig, strict=True))
        vec_of = dict(zip(both.tolist(), vec, strict=True))
        bounds = self.p.bound(smp)
        for gi in gaps:
            g = int(gi)
            qa, qb = fol.q[g], fol.q[g + 1]
            dq = np.abs(qb - qa)
            j = int(np.argmax(dq))
            s, idx = self.loc(g, g + 1)
            self.status[g + 1] = PathStatus.BRANCH_SWITCH
            cause, limit_joint = "discontinuity", None
            for cand in np.flatnonzero(smp.valid[g + 1]):
                v = smp.q[g + 1, cand]
                v = v + TAU * np.round((qa - v) / TAU)
                if np.all(np.abs(v - qa) <= bounds[g]):
                    out = (v < robot.lower) | (v > robot.upper)
                    if np.any(out):
                        cause, limit_joint = "joint limit", int(np.flatnonzero(out)[0])
                        break
            smin = min(sig_of[g], sig_of[g + 1])
            if cause == "discontinuity" and smin < self.p.cfg.singular_sigma:
                k = g if sig_of[g] <= sig_of[g + 1] else g + 1
                rate = float(dq[j] / (smp.s[g + 1] - smp.s[g]))
                self.problems.append(
                    self.near_singular(
                        s,
                        idx,
                        j,
                        rate,
                        float(smp.s[k]),
                        float(smin),
                        vec_of[k],
                        unresolved=True,
                        remedy=self.start_reconfiguration() if g == 0 else None,
                    )
                )
                self.status[g : g + 2] = PathStatus.NEAR_SINGULAR
                self.flipped[g : g + 2] = True
                continue
            self.problems.append(
                BranchProblem(
                    s,
                    idx,
                    slot_before=int(fol.slot[g]),
                    slot_after=int(fol.slot[g + 1]),
                    q_before=qa.copy(),
                    q_after=qb.copy(),
                    jump=float(dq[j]),
                    joint=j,
                    cause=cause,
                    limit_joint=limit_joint,
                    remedy=self.remedy_for(g, free),
                )
            )

    def near_singular(
        self,
        s: tuple[float, float],
        idx: tuple[int, int],
        joint: int,
        rate: float,
        peak_s: float,
        sigma: float,
        v: FloatArray,
        *,
        crossing: bool = False,
        unresolved: bool = False,
        remedy: Remedy | None = None,
    ) -> NearSingular:
        length = self.p.path.length
        speed = self.p.cfg.speed
        vmax = self.robot.vmax
        vj = None if vmax is None else float(vmax[joint])
        return NearSingular(
            s,
            idx,
            joint=joint,
            peak_rate=rate,
            peak_s=peak_s,
            rate_per_length=rate / length,
            joint_speed=None if speed is None else rate * speed / length,
            vmax=vj,
            max_tool_speed=None if vj is None or rate == 0 else vj * length / rate,
            sigma_min=sigma,
            joints=_singular_joints(v),
            crossing=crossing,
            unresolved=unresolved,
            remedy=remedy,
        )

    def singular(self) -> None:
        fol, smp = self.fol, self.smp
        rates = self.p.rates(smp, fol)
        ratio, top = self.p.rate_ratio(smp, fol)
        flag = top >= 1.0
        cont = fol.gap == 0
        crossing = np.zeros(self.m - 1, bool)
        if self.p.cfg.solver != "general":
            crossing = cont & (fol.slot[:-1] != fol.slot[1:]) & (fol.slot[:-1] >= 0)
        flag[:-1] |= crossing
        flag[1:] |= crossing
        has = fol.slot >= 0
        chosen_singular = np.zeros(self.m, bool)
        chosen_singular[has] = smp.singular[np.flatnonzero(has), fol.slot[has]]
        flag |= chosen_singular
        flag &= has
        # Runs, split at gaps that are not continuous.
        for a, b in _runs(flag):
            cuts = [a] + [g + 1 for g in range(a, b) if fol.gap[g] != 0] + [b + 1]
            for lo, hi in itertools.pairwise(cuts):
                if self.flipped[lo:hi].all():
                    continue  # already an unresolved flip record (no rate across it)
                self.add_stretch(lo, hi - 1, rates, ratio, top, crossing)

    def add_stretch(
        self,
        a: int,
        b: int,
        rates: FloatArray,
        ratio: FloatArray,
        top: FloatArray,
        crossing: npt.NDArray[np.bool_],
    ) -> None:
        """A near-singular stretch of samples ``a`` … ``b``: ``rates`` are the signed
        joint rates, ``ratio`` and ``top`` their trigger ratios and its row maxima."""
        fol, smp = self.fol, self.smp
        k = a + int(np.argmax(top[a : b + 1]))
        j = int(np.argmax(ratio[k]))
        idx = np.arange(a, b + 1)
        if idx.size > 128:
            idx = np.unique(np.concatenate([np.linspace(a, b, 128).astype(np.intp), [k]]))
        sig, vec = scaled_sigma(self.robot, fol.q[idx])
        i = int(np.argmin(sig))
        s, loc = self.loc(a, b)
        cross = bool(crossing[a:b].any()) if b > a else False
        self.problems.append(
            self.near_singular(
                s,
                loc,
                j,
                abs(float(rates[k, j])),
                float(smp.s[k]),
                float(sig[i]),
                vec[i],
                crossing=cross,
            )
        )
        self.status[a : b + 1] = np.where(
            self.status[a : b + 1] == PathStatus.OK,
            PathStatus.NEAR_SINGULAR,
            self.status[a : b + 1],
        )

    def run(self) -> tuple[list[Problem], npt.NDArray[np.uint8]]:
        self.unreachable()
        self.limits()
        self.breaks()
        self.singular()
        self.problems.sort(key=lambda p: (p.s[0], p.kind))
        return self.problems, self.status


def diagnose(
    planner: _Planner, smp: Samples, fol: Search
) -> tuple[list[Problem], npt.NDArray[np.uint8]]:
    """The problem records (sorted by ``s``) and the per-sample :class:`PathStatus`."""
    return _Diagnosis(planner, smp, fol).run()
