"""The 2π-equivalents of one joint vector inside the joint limits
(:meth:`sixr.Robot.equivalents`), bounded and finite-checked."""

from __future__ import annotations

import numpy as np

from ._validate import FloatArray

#: Most rows :func:`equivalents` returns (48 MB): far more than any real arm has
#: (a ±400° joint has 3 equivalents, six of them 729); beyond it the limits are not
#: those of a physical arm and the product of the per-joint counts would not fit in
#: memory (±1000 rad on six joints: 319⁶ ≈ 10¹⁵ rows).
MAX_ROWS = 1 << 20

#: Largest |q| (radians) whose 2π-equivalents are computed: float64's spacing at
#: 1e6 is 1.2e-10 rad, so ``q + 2π·k`` stays a multiple of 2π away from q to ~1e-10;
#: at 6e16 the spacing is 8 rad and the "equivalents" would be arbitrary.
MAX_ANGLE = 1e6


def equivalents(v: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """Every ``v + 2π·k`` (integer ``k`` per joint) inside ``[lower, upper]``; a joint
    with an infinite limit keeps its value. ``v``, ``lower``, ``upper``: shape (6,)."""
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"q: joint {j + 1} is {v[j]}; expected finite joint angles (radians)")
    huge = np.flatnonzero(np.abs(v) > MAX_ANGLE)
    if huge.size:
        j = int(huge[0])
        raise ValueError(
            f"q: joint {j + 1} is {v[j]:.6g} rad; equivalents need |q| ≤ {MAX_ANGLE:g} rad "
            "(beyond, float64's spacing there is too coarse to add multiples of 2π "
            "exactly)"
        )
    counts: list[int] = []
    options: list[FloatArray] = []
    for i in range(6):
        lo, hi = float(lower[i]), float(upper[i])
        if not (np.isfinite(lo) and np.isfinite(hi)):
            options.append(np.array([v[i]]))
            counts.append(1)
            continue
        k0 = np.ceil((lo - v[i]) / (2 * np.pi))
        k1 = np.floor((hi - v[i]) / (2 * np.pi))
        count = max(0, int(k1 - k0) + 1)
        counts.append(count)
        if count > MAX_ROWS:
            options.append(np.empty(0))  # refused below, with the others' counts
            continue
        options.append(v[i] + 2 * np.pi * np.arange(k0, k1 + 1))
    total = 1
    for c in counts:
        total *= c
    if total > MAX_ROWS:
        raise ValueError(
            f"lower/upper: the joint limits allow {' × '.join(map(str, counts))} = {total:.3g} "
            f"equivalents of q, more than {MAX_ROWS}; limits of a physical arm span a few "
            "turns per joint"
        )
    grids = np.meshgrid(*options, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=-1)
