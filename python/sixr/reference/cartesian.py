"""Numpy reference of Cartesian paths: path sampling, and the global branch choice.

Written for clarity and independence from :mod:`sixr.cartesian`:

* the path poses use unit quaternions (the textbook slerp formula with sines, and
  quaternion exp/log for the blends) where the package uses rotation matrices and
  Rodrigues' formula;
* the branch choice enumerates every node explicitly — each valid IK slot times each
  of its 2π-equivalents inside the joint limits — and runs the layered dynamic
  programme on full transition matrices, where the Rust search carries bundles of
  equivalents (``sixr_core::cartesian::follow``). Same objective: fewest breaks, then
  least weighted joint distance; the same restart rule after a break (every node of
  the next layer with nodes, from the cheapest node seen last).

Also :func:`greedy`, the per-sample nearest-neighbour choice the global one is
compared with.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .._validate import FloatArray

__all__ = ["follow", "greedy", "grid", "path_poses", "quat_from_matrix", "quat_slerp"]

TAU = 2.0 * np.pi


# ------------------------------------------------------------------- quaternions
def quat_from_matrix(R: npt.ArrayLike) -> FloatArray:
    """Unit quaternions ``(w, x, y, z)`` of rotation matrices (..., 3, 3) (Shepperd)."""
    R = np.asarray(R, dtype=np.float64)
    shape = R.shape[:-2]
    R = R.reshape(-1, 3, 3)
    q = np.empty((R.shape[0], 4))
    tr = np.trace(R, axis1=1, axis2=2)
    for n in range(R.shape[0]):
        m = R[n]
        cands = [tr[n], m[0, 0], m[1, 1], m[2, 2]]
        k = int(np.argmax(cands))
        if k == 0:
            w = 0.5 * np.sqrt(1 + tr[n])
            q[n] = [
                w,
                (m[2, 1] - m[1, 2]) / (4 * w),
                (m[0, 2] - m[2, 0]) / (4 * w),
                (m[1, 0] - m[0, 1]) / (4 * w),
            ]
        else:
            i = k - 1
            j, l = (i + 1) % 3, (i + 2) % 3
            r = 0.5 * np.sqrt(1 + m[i, i] - m[j, j] - m[l, l])
            v = np.zeros(3)
            v[i] = r
            v[j] = (m[j, i] + m[i, j]) / (4 * r)
            v[l] = (m[l, i] + m[i, l]) / (4 * r)
            q[n] = [(m[l, j] - m[j, l]) / (4 * r), *v]
    return q.reshape((*shape, 4))


def quat_to_matrix(q: FloatArray) -> FloatArray:
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def _qmul(a: FloatArray, b: FloatArray) -> FloatArray:
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        -1,
    )


def _qconj(q: FloatArray) -> FloatArray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _qexp(v: FloatArray) -> FloatArray:
    """Quaternion of the rotation vector ``v`` (angle |v|)."""
    th = np.linalg.norm(v, axis=-1, keepdims=True)
    half = 0.5 * th
    k = np.where(th > 1e-12, np.sin(half) / np.where(th > 0, th, 1.0), 0.5)
    return np.concatenate([np.cos(half), k * v], -1)


def _qlog(q: FloatArray) -> FloatArray:
    """Rotation vector of a unit quaternion, the short way (angle ≤ π)."""
    q = np.where(q[..., :1] < 0, -q, q)
    n = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    th = 2 * np.arctan2(n, q[..., :1])
    return np.where(n > 1e-15, q[..., 1:] * th / np.where(n > 0, n, 1.0), 2 * q[..., 1:])


def quat_slerp(qa: FloatArray, qb: FloatArray, u: FloatArray) -> FloatArray:
    """Spherical linear interpolation, the short way: ``sin((1−u)Ω)/sin Ω·qa +
    sin(uΩ)/sin Ω·qb`` (``qb`` negated when ``qa·qb < 0``)."""
    d = np.sum(qa * qb, -1, keepdims=True)
    qb = np.where(d < 0, -qb, qb)
    d = np.abs(d)
    om = np.arccos(np.clip(d, -1, 1))
    so = np.sin(om)
    u = np.asarray(u)[..., None]
    lin = so < 1e-9
    a = np.where(lin, 1 - u, np.sin((1 - u) * om) / np.where(lin, 1, so))
    b = np.where(lin, u, np.sin(u * om) / np.where(lin, 1, so))
    out = a * qa + b * qb
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


# --------------------------------------------------------------------- the path
def _segments(poses: FloatArray, L: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    p = poses[:, :3, 3]
    q = quat_from_matrix(poses[:, :3, :3])
    dots = np.abs(np.sum(q[:-1] * q[1:], -1))
    ang = 2 * np.arccos(np.clip(dots, -1, 1))
    seg = np.linalg.norm(np.diff(p, axis=0), axis=-1) + L * ang
    return p, q, seg


def path_poses(
    poses: npt.ArrayLike, s: npt.ArrayLike, rotation_length: float, blend: float = 0.0
) -> FloatArray:
    """Poses (M, 4, 4) of the path through ``poses`` (P, 4, 4) at parameters ``s``
    (M,): the same contract as :meth:`sixr.cartesian.CartesianPath.sample` (one blend
    radius for all via poses)."""
    T = np.asarray(poses, dtype=np.float64)
    s = np.atleast_1d(np.asarray(s, dtype=np.float64))
    L = float(rotation_length)
    p, q, seg = _segments(T, L)
    lam_v = np.concatenate([[0.0], np.cumsum(seg)])
    total = lam_v[-1]
    out = np.zeros((s.shape[0], 4, 4))
    out[:, 3, 3] = 1
    for n, sv in enumerate(np.clip(s, 0, 1)):
        lam = sv * total
        i = min(int(np.searchsorted(lam_v, lam, side="right")) - 1, len(seg) - 1)
        u = (lam - lam_v[i]) / seg[i]
        pos = p[i] + u * (p[i + 1] - p[i])
        quat = quat_slerp(q[i], q[i + 1], u)
        # Blend of the nearest via pose, if inside its window.
        v = i + 1 if u > 0.5 else i
        if 0 < v < len(seg) and blend > 0:
            tau = min(blend, seg[v - 1] / 2, seg[v] / 2)
            d = lam - lam_v[v]
            if abs(d) < tau:
                a1 = (p[v] - p[v - 1]) / seg[v - 1]
                a2 = (p[v + 1] - p[v]) / seg[v]
                k = (d + tau) ** 2 / (4 * tau)
                pos = p[v] + a1 * d + (a2 - a1) * k
                qv = q[v]
                w1 = _qlog(_qmul(_qconj(qv), q[v - 1])) * (-1.0 / seg[v - 1])
                w2 = _qlog(_qmul(_qconj(qv), q[v + 1])) / seg[v]
                quat = _qmul(qv, _qexp(w1 * d + (w2 - w1) * k))
        out[n, :3, 3] = pos
        out[n, :3, :3] = quat_to_matrix(quat)
    return out


def grid(
    poses: npt.ArrayLike, rotation_length: float, max_step: float, max_rot_step: float
) -> FloatArray:
    """Path parameters with position steps ≤ ``max_step`` and rotation steps ≤
    ``max_rot_step`` (no blends): uniform per segment, every pose included."""
    T = np.asarray(poses, dtype=np.float64)
    p, q, seg = _segments(T, float(rotation_length))
    lam_v = np.concatenate([[0.0], np.cumsum(seg)])
    dots = np.abs(np.sum(q[:-1] * q[1:], -1))
    ang = 2 * np.arccos(np.clip(dots, -1, 1))
    dist = np.linalg.norm(np.diff(p, axis=0), axis=-1)
    parts = []
    for i in range(len(seg)):
        n = max(1, int(np.ceil(max(dist[i] / max_step, ang[i] / max_rot_step) - 1e-9)))
        parts.append(lam_v[i] + seg[i] * np.arange(n) / n)
    parts.append([lam_v[-1]])
    return np.concatenate(parts) / lam_v[-1]


# ---------------------------------------------------------------- branch choice
def _nodes(
    qk: FloatArray, valid: npt.NDArray[np.bool_], lo: FloatArray, hi: FloatArray
) -> tuple[FloatArray, npt.NDArray[np.intp]]:
    """Every (slot, 2π-equivalent inside the limits) of one sample: values (n, 6) and
    their slots (n,). Unlimited joints keep their one value."""
    vals, slots = [], []
    for slot in np.flatnonzero(valid):
        options = []
        for j in range(6):
            v = qk[slot, j]
            if np.isinf(lo[j]) and np.isinf(hi[j]):
                options.append(np.array([v]))
                continue
            t = np.arange(-8, 9)
            cand = v + TAU * t
            options.append(cand[(cand >= lo[j]) & (cand <= hi[j])])
        if any(o.size == 0 for o in options):
            continue
        grids = np.meshgrid(*options, indexing="ij")
        combo = np.stack([g.ravel() for g in grids], -1)
        vals.append(combo)
        slots.append(np.full(combo.shape[0], slot))
    if not vals:
        return np.zeros((0, 6)), np.zeros(0, np.intp)
    return np.concatenate(vals), np.concatenate(slots)


def follow(
    q: npt.ArrayLike,
    valid: npt.ArrayLike,
    bound: npt.ArrayLike,
    lower: npt.ArrayLike,
    upper: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
    q_start: npt.ArrayLike | None = None,
    start_tolerance: float = 1e-3,
) -> tuple[FloatArray, npt.NDArray[np.int64], int, float]:
    """The global branch choice by explicit enumeration.

    Parameters
    ----------
    q : array-like, shape (M, K, 6)
        IK solutions per sample (NaN-padded).
    valid : array-like of bool, shape (M, K)
    bound : array-like, shape (M − 1, 6)
        Largest joint step per gap and joint (< π).
    lower, upper : array-like, shape (6,)
        Joint limits.
    weights : array-like, shape (6,), optional
        Weights of the distance ``√Σ (w Δq)²`` (default 1).
    q_start : array-like, shape (6,), optional
        Start at the node of sample 0 equal to it (within ``start_tolerance``).

    Returns
    -------
    q : ndarray, shape (M, 6)
        Chosen joint values (NaN where a sample has no node).
    slot : ndarray, shape (M,)
        Chosen slots (−1 where none).
    breaks : int
        Restarts (jumps and crossings of samples without nodes).
    cost : float
        Sum of the weighted steps between chosen nodes of neighbouring samples.
    """
    q = np.asarray(q, dtype=np.float64)
    valid = np.asarray(valid, bool)
    bound = np.asarray(bound, dtype=np.float64)
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    w = np.ones(6) if weights is None else np.asarray(weights, float)
    m = q.shape[0]
    nodes = [_nodes(q[k], valid[k], lo, hi) for k in range(m)]
    # A joint without limits may take any equivalent: its step is the wrapped one.
    free = np.isinf(lo) & np.isinf(hi)

    def diff(a: FloatArray, b: FloatArray) -> FloatArray:
        d = a - b
        return np.where(free, (d + np.pi) % TAU - np.pi, d)

    # Per layer: lexicographic value (breaks, cost) of every node and its parent.
    brk: list[npt.NDArray[np.int64]] = []
    cost: list[FloatArray] = []
    parent: list[npt.NDArray[np.intp]] = []  # index into the previous non-empty layer
    prev_layer: list[int] = []
    last = -1
    for k in range(m):
        vals, _ = nodes[k]
        n = vals.shape[0]
        b = np.full(n, np.iinfo(np.int64).max // 2, np.int64)
        c = np.full(n, np.inf)
        par = np.full(n, -1, np.intp)
        if n and last < 0:
            if q_start is None:
                b[:], c[:] = 0, 0.0
            elif k == 0:
                d = np.abs(vals - np.asarray(q_start, float)).max(-1)
                i = int(np.argmin(d))
                if d[i] > start_tolerance:
                    raise ValueError("q_start: no node of the first sample matches it")
                b[i], c[i] = 0, 0.0
        elif n:
            pv = nodes[last][0]
            if last == k - 1:
                step = diff(vals[None, :, :], pv[:, None, :])
                ok = np.all(np.abs(step) <= bound[k - 1][None, None, :], -1)
                dist = np.sqrt(((w * step) ** 2).sum(-1))
                cb = np.where(ok, brk[last][:, None], np.iinfo(np.int64).max // 2)
                cc = np.where(ok, cost[last][:, None] + dist, np.inf)
                for j in range(n):
                    order = np.lexsort((cc[:, j], cb[:, j]))
                    i = order[0]
                    if ok[i, j] and np.isfinite(cc[i, j]):
                        b[j], c[j], par[j] = cb[i, j], cc[i, j], i
            if not np.any(par >= 0):
                best = int(np.lexsort((cost[last], brk[last]))[0])
                b[:] = brk[last][best] + 1
                c[:] = cost[last][best] + np.sqrt(((w * diff(vals, pv[best])) ** 2).sum(-1))
                par[:] = best
        brk.append(b)
        cost.append(c)
        parent.append(par)
        prev_layer.append(last)
        if n and np.any(np.isfinite(c)):
            last = k
    out_q = np.full((m, 6), np.nan)
    out_slot = np.full(m, -1, np.int64)
    if last < 0:
        return out_q, out_slot, 0, 0.0
    i = int(np.lexsort((cost[last], brk[last]))[0])
    total_breaks = int(brk[last][i])
    k = last
    while k >= 0 and i >= 0:
        out_q[k] = nodes[k][0][i]
        out_slot[k] = nodes[k][1][i]
        i, k = int(parent[k][i]), prev_layer[k]
    # Unwrap the free joints along the sequence (as the Rust search reports them).
    for k in range(1, m):
        if np.all(np.isfinite(out_q[k])) and np.all(np.isfinite(out_q[k - 1])):
            out_q[k] = out_q[k - 1] + diff(out_q[k], out_q[k - 1])
    steps = np.sqrt(((w * np.diff(out_q, axis=0)) ** 2).sum(-1))
    return out_q, out_slot, total_breaks, float(np.nansum(steps))


def greedy(
    q: npt.ArrayLike,
    valid: npt.ArrayLike,
    q0: npt.ArrayLike,
    lower: npt.ArrayLike,
    upper: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
) -> tuple[FloatArray, npt.NDArray[np.int64], float]:
    """Nearest neighbour, sample by sample: each sample takes the node nearest to the
    previous choice (no continuity bound, no look-ahead), starting from ``q0``.
    Returns ``(q (M, 6), slot (M,), cost)``."""
    q = np.asarray(q, dtype=np.float64)
    valid = np.asarray(valid, bool)
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    w = np.ones(6) if weights is None else np.asarray(weights, float)
    prev = np.asarray(q0, float)
    out_q = np.full((q.shape[0], 6), np.nan)
    out_slot = np.full(q.shape[0], -1, np.int64)
    for k in range(q.shape[0]):
        vals, slots = _nodes(q[k], valid[k], lo, hi)
        if vals.shape[0] == 0:
            continue
        d = np.sqrt(((w * (vals - prev)) ** 2).sum(-1))
        i = int(np.argmin(d))
        out_q[k], out_slot[k] = vals[i], slots[i]
        prev = vals[i]
    steps = np.sqrt(((w * np.diff(out_q, axis=0)) ** 2).sum(-1))
    return out_q, out_slot, float(np.nansum(steps))
