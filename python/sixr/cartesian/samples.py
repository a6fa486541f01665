"""The planner's working state: the sample set (:class:`Samples`: path parameters,
poses and their IK solutions, sorted by ``s``), one result of the Rust search
(:class:`Search`) and the joint rates along a chosen sequence (:func:`joint_rates`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._validate import FloatArray

__all__ = ["Samples", "Search", "joint_rates"]


class Samples:
    """The working set of samples: path parameters, poses and their IK solutions,
    kept sorted by ``s``."""

    def __init__(self, s: FloatArray, T: FloatArray, sol: Any) -> None:
        self.s = s
        self.T = T
        self.q = np.ascontiguousarray(sol.q)
        self.valid = np.asarray(sol.valid, bool)
        self.singular = np.asarray(sol.singular, bool)
        self.within = np.asarray(sol.within_limits, bool)
        self.count = np.asarray(sol.count)
        self.ik_status = np.asarray(sol.status, np.uint8)
        #: Approximate-IK deviation of unreachable samples (NaN elsewhere), set by the
        #: planner's last step.
        self.deviation = np.full(self.s.shape[0], np.nan)

    def __len__(self) -> int:
        return int(self.s.shape[0])

    def insert(self, s: FloatArray, T: FloatArray, sol: Any) -> None:
        """Adds samples (keeping the order of ``s``)."""
        order = np.argsort(np.concatenate([self.s, s]), kind="stable")
        self.s = np.concatenate([self.s, s])[order]
        self.T = np.concatenate([self.T, T])[order]
        self.q = np.ascontiguousarray(np.concatenate([self.q, sol.q])[order])
        self.valid = np.concatenate([self.valid, sol.valid])[order]
        self.singular = np.concatenate([self.singular, sol.singular])[order]
        self.within = np.concatenate([self.within, sol.within_limits])[order]
        self.count = np.concatenate([self.count, sol.count])[order]
        self.ik_status = np.concatenate([self.ik_status, sol.status])[order]
        self.deviation = np.concatenate([self.deviation, np.full(s.shape[0], np.nan)])[order]

    def replace(self, idx: npt.NDArray[np.intp], sol: Any) -> None:
        """New IK solutions for the samples ``idx``."""
        self.q[idx] = sol.q
        self.valid[idx] = sol.valid
        self.singular[idx] = sol.singular
        self.within[idx] = sol.within_limits
        self.count[idx] = sol.count
        self.ik_status[idx] = sol.status

    def remove(self, idx: npt.NDArray[np.intp]) -> None:
        keep = np.ones(len(self), bool)
        keep[idx] = False
        for name in (
            "s",
            "T",
            "q",
            "valid",
            "singular",
            "within",
            "count",
            "ik_status",
            "deviation",
        ):
            setattr(self, name, getattr(self, name)[keep])
        self.q = np.ascontiguousarray(self.q)


@dataclass(frozen=True)
class Search:
    """One result of the Rust search (see ``sixr_core::cartesian::follow``)."""

    q: FloatArray  # (M, 6), NaN where no node
    slot: npt.NDArray[np.int64]  # (M,)
    gap: npt.NDArray[np.uint8]  # (M − 1,): 0 continuous, 1 jump, 2 hole
    step: FloatArray  # (M − 1,)
    cost: float
    breaks: int
    peak_states: int
    truncated: bool

    @property
    def jumps(self) -> int:
        """Number of breaks between samples that both have a node."""
        return int(np.count_nonzero(self.gap == 1))


def joint_rates(s: FloatArray, q: FloatArray, gap: npt.NDArray[np.uint8]) -> FloatArray:
    """``dq/ds`` (M, 6) by finite differences along each continuous piece
    (second-order central differences inside, one-sided at the piece ends); NaN where
    a sample has no joint vector, 0 for isolated samples.

    ``np.gradient`` of each piece bit for bit, in one Rust pass
    (``sixr_core::cartesian::joint_rates``)."""
    out: FloatArray = _core.cartesian_rates(
        np.ascontiguousarray(s, dtype=np.float64),
        np.ascontiguousarray(q, dtype=np.float64),
        np.ascontiguousarray(gap, dtype=np.uint8),
    )
    return out
