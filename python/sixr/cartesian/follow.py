"""Following a Cartesian path with the arm: IK of every sample, the global branch
choice, and adaptive refinement.

The planner (:func:`follow`, behind :meth:`sixr.Robot.cartesian_path`):

1. samples the path by tolerances (:meth:`CartesianPath.grid`) and solves the IK of
   all samples in one batch call (any solver);
2. runs the global branch choice in Rust (``sixr._core.cartesian_follow``: fewest
   breaks, then least weighted joint distance) with a continuity bound per gap;
3. refines, in rounds of one batch IK call each: it bisects every gap that breaks the
   sequence (down to a floor: to tell a real discontinuity from coarse sampling), the
   boundaries of stretches without solutions and the crossings of singular sets
   (to locate them), every gap whose joint-space midpoint leaves the path by more than
   the tolerance (this catches "shortcuts" through another branch), and finally the
   gaps around the peak joint rate of each near-singular stretch (so the peak is
   resolved);
4. drops samples whose IK is inconsistent with both neighbours (a branch missing at a
   single sample, as the IK may do very near singular poses) and hands over to the
   diagnosis.

The continuity bound of a gap of combined length ``Δλ`` is
``B = β·√(Δλ / λ_ref)`` (β = ``continuity``, λ_ref = 1% of the robot's scale), the same
for every joint and below π. A branch followed continuously moves its joints by
``O(Δλ)``, a jump to another branch by ``O(1)``; the square root lies between both, so
bisection separates them: a continuous motion at rate ``g`` (rad per length) passes
once ``Δλ ≤ β² λ_ref / g²``, a jump of ``D`` fails once ``Δλ < λ_ref (D/β)²``. With a
tool ``speed`` and the robot's joint speed limits the final search also bounds each
joint's step by ``vmax_j · Δλ / speed`` and keeps that result unless it needs more
breaks than the continuity bound alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._validate import FloatArray, as_joints
from .geometry import CartesianPath, rotation_angle
from .samples import Samples, Search, joint_rates
from .settings import BOUND_CAP, Settings

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["follow_samples"]

#: A sample's IK solution must match ``q_start`` to this (rad) to start there.
START_TOLERANCE = 1e-3
#: Past a break, the ended branch is followed (nearest solution) for at most
#: TRACK_SAMPLES samples, while its step stays below TRACK_STOP rad and until
#: TRACK_CALM steps in a row are within the bound.
TRACK_SAMPLES = 4096
TRACK_STOP = 2.0
TRACK_CALM = 16
TAU = 2.0 * np.pi


class _Planner:
    """State of one :func:`follow_samples` call."""

    def __init__(
        self,
        robot: Robot,
        path: CartesianPath,
        q_start: FloatArray | None,
        cfg: Settings,
    ) -> None:
        self.robot = robot
        self.path = path
        self.q_start = q_start
        self.cfg = cfg
        self.L = robot.scale
        self.lam_ref = 0.01 * robot.scale
        self.lower = [float(v) for v in robot.lower]
        self.upper = [float(v) for v in robot.upper]
        self.ik_calls = 0
        self._verified: tuple[FloatArray, npt.NDArray[np.int64], npt.NDArray[np.bool_]] | None = (
            None
        )
        self.notes: list[str] = []
        self.rounds = 0
        #: Samples of the first grid (before refinement).
        self.initial_samples = 0
        self._rates_key: tuple[FloatArray, Search] | None = None
        self._norm_key: tuple[FloatArray, FloatArray] | None = None
        self._rates_memo: dict[str, Any] = {}

    # --------------------------------------------------------------------- pieces
    def ik(self, T: FloatArray, q_ref: FloatArray | None) -> Any:
        self.ik_calls += 1
        return self.robot.ik(T, self.cfg.solver, q_ref=q_ref)  # type: ignore[arg-type]

    def normalised(self, smp: Samples) -> FloatArray:
        """Combined length of each gap over λ_ref (cached per ``smp.s``, which
        :class:`Samples` replaces, never changes in place; read-only)."""
        key = self._norm_key
        if key is None or key[0] is not smp.s:
            norm = self.path.length * np.diff(smp.s) / self.lam_ref
            norm.flags.writeable = False
            key = self._norm_key = (smp.s, norm)
        return key[1]

    def bound(self, smp: Samples, speed_limited: bool = False) -> FloatArray:
        n = self.normalised(smp)
        b = np.minimum(BOUND_CAP, self.cfg.continuity * np.sqrt(n))
        if not speed_limited:
            # The floor per gap before the repeat: the same values, one (M − 1, 6) pass
            # less.
            return np.repeat(np.maximum(b, 1e-300)[:, None], 6, axis=1)
        out = np.repeat(b[:, None], 6, axis=1)
        if speed_limited:
            vmax = self.robot.vmax
            assert vmax is not None and self.cfg.speed is not None
            dt = self.path.length * np.diff(smp.s) / self.cfg.speed
            out = np.minimum(out, vmax[None, :] * dt[:, None] * (1 + 1e-9))
        return np.ascontiguousarray(np.maximum(out, 1e-300))

    def search(self, smp: Samples, *, start: bool = True, speed_limited: bool = False) -> Search:
        st = None
        if start and self.q_start is not None:
            st = [float(v) for v in self.q_start]
        bound = self.bound(smp, speed_limited)
        out = _core.cartesian_follow(
            smp.q,
            smp.valid.astype(np.uint8),
            bound,
            self.lower,
            self.upper,
            list(self.cfg.weights),
            st,
            START_TOLERANCE,
        )
        return Search(*out)

    def deviation(self, smp: Samples, fol: Search, gaps: npt.NDArray[np.intp]) -> FloatArray:
        """Combined distance (position + L·angle) of the joint-space midpoints of the
        gaps from the path at the midpoint parameter: FK of the midpoints, the path
        there and the distance (the formula of `rotation_angle`, within a few ulps of
        numpy's) in one Rust pass (``sixr_core::cartesian::midpoint_deviation``)."""
        if gaps.size == 0:
            return np.zeros(0)
        out: FloatArray = _core.cartesian_midpoint_deviation(
            self.robot._core,
            *self.path.segment_data(),
            smp.s,
            fol.q,
            np.ascontiguousarray(gaps, dtype=np.int64),
            self.path.rotation_length,
        )
        return out

    def refine_gaps(self, smp: Samples, fol: Search) -> npt.NDArray[np.bool_]:
        """Gaps to bisect for structural reasons (breaks, boundaries, crossings,
        deviations)."""
        cfg = self.cfg
        norm = self.normalised(smp)
        has = fol.slot >= 0
        want = (fol.gap == 1) & (norm > cfg.floor)
        boundary = (fol.gap == 2) & (has[:-1] != has[1:])
        want |= boundary & (norm > cfg.boundary_floor)
        cont = fol.gap == 0
        if cfg.solver != "general":
            crossing = cont & (fol.slot[:-1] != fol.slot[1:])
            want |= crossing & (norm > cfg.boundary_floor)
        cand = cont & ~want & (norm > cfg.floor)
        # Gaps verified in an earlier round (same ends, same slots) need no new check.
        passed = np.zeros(len(smp) - 1, bool)
        if self._verified is not None:
            ps, pslot, pok = self._verified
            i = np.clip(np.searchsorted(ps, smp.s[:-1]), 0, max(ps.shape[0] - 2, 0))
            same = (ps[i] == smp.s[:-1]) & (ps[i + 1] == smp.s[1:])
            same &= (pslot[i] == fol.slot[:-1]) & (pslot[i + 1] == fol.slot[1:]) & pok[i]
            passed = cand & same
        idx = np.flatnonzero(cand & ~passed)
        dev = self.deviation(smp, fol, idx)
        bad = dev > cfg.tolerance
        want[idx[bad]] = True
        passed[idx[~bad]] = True
        self._verified = (smp.s.copy(), fol.slot.copy(), passed)
        # The branch that ends at a break may continue at a high rate: follow it past
        # the break (nearest solution) and bisect every gap it needs, so that a fast
        # stretch is resolved in parallel rather than one gap per round.
        breaks = np.flatnonzero(fol.gap == 1)
        bound = self.bound(smp)[:, 0] if breaks.size else np.zeros(0)
        for g in breaks:
            for k in self.track(smp, fol.q[g], int(g) + 1, bound):
                if norm[k] > cfg.floor:
                    want[k] = True
        return want

    def track(self, smp: Samples, v: FloatArray, k0: int, bound: FloatArray) -> list[int]:
        """Gaps along the nearest-solution continuation of the joint vector ``v`` from
        sample ``k0`` on whose step exceeds the bound. Stops where the nearest solution
        is more than :data:`TRACK_STOP` rad away (a real jump), or after
        :data:`TRACK_CALM` steps in a row within the bound (the branch is slow again)."""
        out: list[int] = []
        calm = 0
        for k in range(k0, min(len(smp), k0 + TRACK_SAMPLES)):
            ok = smp.valid[k] & smp.within[k]
            if not ok.any():
                break
            c = smp.q[k, ok]
            w = c + TAU * np.round((v - c) / TAU)
            step = np.abs(w - v).max(-1)
            i = int(np.argmin(step))
            if step[i] > TRACK_STOP:
                break
            if step[i] > bound[k - 1]:
                out.append(k - 1)
                calm = 0
            else:
                calm += 1
                if calm >= TRACK_CALM:
                    break
            v = w[i]
        return out

    def _memo(self, smp: Samples, fol: Search) -> dict[str, Any]:
        """Per-pair cache of the rates: the refinement, the diagnosis and the result
        all need them for the final sequence. The arrays of :class:`Samples` are
        replaced, never changed in place, when samples are added or removed, so the
        identity of ``smp.s`` and ``fol`` is the key."""
        key = self._rates_key
        if key is None or key[0] is not smp.s or key[1] is not fol:
            self._rates_key = (smp.s, fol)
            self._rates_memo = {}
        return self._rates_memo

    def rates(self, smp: Samples, fol: Search) -> FloatArray:
        """:func:`joint_rates` of the sequence ``fol`` on the samples ``smp`` (cached)."""
        memo = self._memo(smp, fol)
        if "rates" not in memo:
            memo["rates"] = joint_rates(smp.s, fol.q, fol.gap)
        out: FloatArray = memo["rates"]
        return out

    def rate_ratio(self, smp: Samples, fol: Search) -> tuple[FloatArray, FloatArray]:
        """Per sample and joint the trigger ratio (≥ 1: flagged) of ``|dq/ds|``, and
        its largest value per sample, cached like :meth:`rates`. One Rust pass
        (``sixr_core::cartesian::rate_ratio``) for numpy's ``abs``, products,
        ``maximum``, ``nan_to_num`` and ``max(-1)``, bit for bit."""
        memo = self._memo(smp, fol)
        if "ratio" not in memo:
            vmax = self.robot.vmax
            speed = None
            if self.cfg.speed is not None and vmax is not None:
                speed = (self.cfg.speed / self.path.length, [float(v) for v in vmax])
            memo["ratio"] = _core.cartesian_rate_ratio(
                self.rates(smp, fol),
                self.L / self.path.length,
                self.cfg.rate_threshold,
                *(speed or (None, None)),
            )
        out: tuple[FloatArray, FloatArray] = memo["ratio"]
        return out

    def peak_gaps(self, smp: Samples, fol: Search) -> tuple[npt.NDArray[np.bool_], list[float]]:
        """Gaps next to the peak rate of each flagged stretch, and the peak values."""
        _, top = self.rate_ratio(smp, fol)
        want = np.zeros(len(smp) - 1, bool)
        peaks: list[float] = []
        norm = self.normalised(smp)
        for a, b in _runs(top >= 1.0):
            k = a + int(np.argmax(top[a : b + 1]))
            peaks.append(float(top[k]))
            for g in (k - 1, k):
                if 0 <= g < len(smp) - 1 and fol.gap[g] == 0 and norm[g] > self.cfg.floor:
                    want[g] = True
        return want, peaks

    def add(self, smp: Samples, fol: Search, gaps: npt.NDArray[np.intp]) -> None:
        """Bisects ``gaps``; re-solves singular samples next to breaks with their
        neighbour as the reference (the free joint of a singular pose), except the
        first sample when ``q_start`` pins it: there the break is a reconfiguration
        at the start that the diagnosis reports (a singular start from which the
        path does not continue)."""
        s_new = 0.5 * (smp.s[gaps] + smp.s[gaps + 1])
        has = fol.slot >= 0
        ref = np.where(has[gaps, None], fol.q[gaps], fol.q[np.minimum(gaps + 1, len(smp) - 1)])
        redo: list[int] = []
        redo_ref: list[FloatArray] = []
        for g in np.flatnonzero(fol.gap == 1):
            for k, other in ((g, g + 1), (g + 1, g)):
                if k == 0 and self.q_start is not None:
                    continue
                if smp.singular[k].any() and has[other]:
                    redo.append(int(k))
                    redo_ref.append(fol.q[other])
        fallback = self.q_start if self.q_start is not None else np.zeros(6)
        ref = np.where(np.isfinite(ref), ref, fallback[None, :])
        T_new = self.path.sample(s_new)
        uniq = sorted(set(redo))
        T_all = np.concatenate([T_new, smp.T[uniq]]) if uniq else T_new
        ref_all = ref
        if uniq:
            first = {k: r for k, r in zip(redo, redo_ref, strict=True)}
            ref_all = np.concatenate([ref, np.stack([first[k] for k in uniq])])
        ref_all = np.ascontiguousarray(np.where(np.isfinite(ref_all), ref_all, 0.0))
        sol = self.ik(T_all, ref_all)
        n = s_new.shape[0]
        if uniq:
            part = _take(sol, slice(n, None))
            smp.replace(np.array(uniq, np.intp), part)
        smp.insert(s_new, T_new, _take(sol, slice(0, n)))

    # ---------------------------------------------------------------------- run
    def run(self) -> tuple[Samples, Search]:
        cfg = self.cfg
        s = self.path.grid(cfg.max_step, cfg.max_rot_step)
        self.initial_samples = int(s.shape[0])
        T = self.path.sample(s)
        ref = None if self.q_start is None else self.q_start
        smp = Samples(s, T, self.ik(T, ref))
        prev_peaks: list[float] | None = None
        fol = self.search(smp)
        for rnd in range(cfg.max_rounds + 1):
            self.rounds = rnd
            want = self.refine_gaps(smp, fol)
            if not want.any():
                want, peaks = self.peak_gaps(smp, fol)
                if prev_peaks is not None and len(peaks) == len(prev_peaks):
                    change = max(
                        (
                            abs(a - b) / max(abs(b), 1e-300)
                            for a, b in zip(peaks, prev_peaks, strict=True)
                        ),
                        default=0.0,
                    )
                    if change < 1e-4:
                        break
                prev_peaks = peaks
                if not want.any():
                    break
            if rnd == cfg.max_rounds:
                self.notes.append(
                    f"refinement stopped after {cfg.max_rounds} rounds with "
                    f"{int(want.sum())} gaps still to bisect"
                )
                break
            self.add(smp, fol, np.flatnonzero(want))
            fol = self.search(smp)
        return self.clean(smp, fol)

    def clean(self, smp: Samples, fol: Search) -> tuple[Samples, Search]:
        """Drops samples whose IK is inconsistent: unreachable poses that the
        approximate IK reaches exactly, and samples that disagree with both
        neighbours when dropping them removes breaks (an IK branch missing at one
        sample). Records the approximate deviation of the unreachable samples."""
        smp.deviation = np.full(len(smp), np.nan)
        out = np.flatnonzero(smp.count == 0)
        if out.size:
            self.ik_calls += 1
            approx = self.robot.ik(smp.T[out], self.cfg.solver, approximate=True)  # type: ignore[arg-type]
            res = np.where(approx.valid, approx.residual, np.inf)
            dev = res.min(-1)
            dev = np.where(np.isfinite(dev), dev, np.nan)
            exact = dev <= 1e-9 * self.L
            if np.any(exact):
                where = ", ".join(f"{x:.6g}" for x in smp.s[out[exact]][:5])
                self.notes.append(
                    f"{int(exact.sum())} sample(s) dropped (s = {where}): the IK found no "
                    "solution but the approximate IK reaches the pose exactly"
                )
            smp.deviation[out] = dev
            if np.any(exact):
                smp.remove(out[exact])
                fol = self.search(smp)
        for _ in range(3):
            if len(smp) < 3:
                break
            iso = np.flatnonzero((fol.gap[:-1] == 1) & (fol.gap[1:] == 1)) + 1
            if iso.size == 0:
                break
            trial = Samples.__new__(Samples)
            trial.__dict__.update({k: v.copy() for k, v in smp.__dict__.items()})
            trial.remove(iso)
            f2 = self.search(trial)
            if f2.breaks >= fol.breaks:
                break
            where = ", ".join(f"{x:.6g}" for x in smp.s[iso][:5])
            self.notes.append(
                f"{iso.size} sample(s) dropped (s = {where}{' …' if iso.size > 5 else ''}): "
                "their IK had no solution continuous with either neighbour"
            )
            smp, fol = trial, f2
        return smp, fol


def _runs(flag: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Maximal runs of True as (first, last) index pairs."""
    if not flag.any():
        return []
    d = np.diff(np.concatenate([[0], flag.astype(np.int8), [0]]))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _take(sol: Any, sl: slice) -> Any:
    """Rows ``sl`` of an :class:`~sixr.IKSolutions`."""
    return type(sol)(*(f[sl] if isinstance(f, np.ndarray) else f for f in sol))


def follow_samples(
    robot: Robot, path: CartesianPath, q_start: npt.ArrayLike | None, cfg: Settings
) -> tuple[Samples, Search, _Planner]:
    """Runs the planner; returns the final samples, the chosen sequence and the
    planner (its notes and counters)."""
    qs = None
    if q_start is not None:
        arr, single = as_joints(q_start, "q_start")
        if not single:
            raise ValueError(f"q_start: expected one joint vector of shape (6,), got {arr.shape}")
        qs = arr[0].copy()
        if not np.all(np.isfinite(qs)):
            raise ValueError("q_start: contains NaN or inf")
        F = robot.fk(qs)
        T0 = path.poses[0]
        dp = float(np.linalg.norm(F[:3, 3] - T0[:3, 3]))
        da = float(rotation_angle(F[:3, :3], T0[:3, :3]))
        if dp > 1e-6 * robot.scale or da > 1e-6:
            raise ValueError(
                f"q_start: FK(q_start) is {dp:.4g} (length unit) and {np.degrees(da):.4g}° "
                "away from the path's first pose; pass the configuration at the first pose "
                "(or put FK(q_start) first in the poses)"
            )
        lo, hi = robot.lower, robot.upper
        out = (qs < lo - 1e-12) | (qs > hi + 1e-12)
        if np.any(out):
            j = int(np.flatnonzero(out)[0])
            raise ValueError(
                f"q_start: joint {j + 1} = {qs[j]:.6g} rad is outside its limits "
                f"[{lo[j]:.6g}, {hi[j]:.6g}]"
            )
    planner = _Planner(robot, path, qs, cfg)
    smp, fol = planner.run()
    return smp, fol, planner
