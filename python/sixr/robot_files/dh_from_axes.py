"""An exact modified-DH model of six revolute axes given as lines in space.

A chain of revolute joints is fixed by its joint axes at the zero configuration (a
point and a direction each, in the base frame) and by the tip pose there:
``T(q) = S_1(q_1) ⋯ S_6(q_6) · T(0)``, with ``S_i`` the rotation by ``q_i`` about
axis i (product of exponentials). Every such chain has a modified (Craig)
Denavit–Hartenberg table ``RotX(α_{i-1}) · TransX(a_{i-1}) · RotZ(q_i + offset_i) ·
TransZ(d_i)`` plus a base and a tool transform with the same FK: DH frame i has its z
axis on joint axis i and its x axis on the common normal to axis i+1. This module
builds it.

Choices where the common normal is not unique (they do not change the FK):

* frame 0 has ``α_0 = a_0 = 0``: its z axis is axis 1, its origin the foot of the
  base origin on axis 1, its x axis the base x axis projected onto the plane normal
  to axis 1 (the base y axis when x is nearly along axis 1). An arm whose first axis
  is the base z axis through the origin gets ``base = I``;
* intersecting axes (``a = 0``): x is ``±(z_i × z_{i+1})``, the sign that keeps the
  joint offset within ±π/2;
* parallel axes: the frame origin is where the previous common normal meets the
  axis (``d = 0`` there), x points to the next axis (``a > 0``); coincident axes keep
  the previous x;
* frame 6: origin the foot of the tip origin on axis 6 (so ``d_6`` is the flange
  distance), x along frame 5's x (``offset_6 = 0``).

Axes within ``parallel_tol`` (|sin| of their angle) of parallel are modelled as
parallel: the exact common normal of two nearly parallel axes lies ~1/angle away,
which makes the table useless in floating point. The caller is told which pairs were
treated so (:attr:`DHModel.snapped`) and checks the FK deviation.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._validate import FloatArray

#: Lengths below this times the chain's length scale are set to 0, and angles within
#: this of a multiple of π/2 are set to it: only rounding noise is removed (the FK
#: moves by less than 1e-13·L), so published tables come out with their exact zeros.
ROUND_OFF = 1e-14


class DHModel(NamedTuple):
    """A modified-DH table with base and tool transforms (see :func:`dh_from_axes`)."""

    alpha: FloatArray
    """α_{i-1} of link i, shape (6,), radians."""
    a: FloatArray
    """a_{i-1} of link i, shape (6,), length unit."""
    d: FloatArray
    """d_i, shape (6,), length unit."""
    offset: FloatArray
    """Joint zero offsets, shape (6,), radians: DH θ_i = q_i + offset_i."""
    base: FloatArray
    """World-to-DH-frame-0 transform, shape (4, 4)."""
    tool: FloatArray
    """DH-frame-6-to-tip transform, shape (4, 4)."""
    snapped: tuple[tuple[int, float], ...]
    """Pairs (i, |sin angle|) of axes i, i+1 (0-based i) that were not exactly parallel
    but within ``parallel_tol``, and were modelled as parallel."""


def _unit(v: FloatArray) -> FloatArray:
    return np.asarray(v / np.linalg.norm(v), dtype=np.float64)


def _frame(x: FloatArray, z: FloatArray, origin: FloatArray) -> FloatArray:
    F = np.eye(4)
    F[:3, 0] = x
    F[:3, 1] = np.cross(z, x)
    F[:3, 2] = z
    F[:3, 3] = origin
    return F


def _angle_about(x0: FloatArray, x1: FloatArray, axis: FloatArray) -> float:
    """Angle that turns unit vector ``x0`` into ``x1`` about ``axis`` (both ⟂ axis)."""
    return float(np.arctan2(np.dot(np.cross(x0, x1), axis), np.dot(x0, x1)))


def _clean_angle(v: float) -> float:
    k = round(v / (np.pi / 2))
    return k * (np.pi / 2) if abs(v - k * (np.pi / 2)) <= ROUND_OFF else v


def _clean_length(v: float, scale: float) -> float:
    return 0.0 if abs(v) <= ROUND_OFF * scale else v


def _project(v: FloatArray, axis: FloatArray) -> FloatArray:
    """``v`` without its component along the unit vector ``axis``."""
    return np.asarray(v - np.dot(v, axis) * axis, dtype=np.float64)


def _foot(point: FloatArray, on: FloatArray, direction: FloatArray) -> FloatArray:
    """Foot of ``point`` on the line through ``on`` with unit ``direction``."""
    return np.asarray(on + np.dot(point - on, direction) * direction, dtype=np.float64)


def chain_scale(points: FloatArray, tip: FloatArray) -> float:
    """A length scale of the chain: the length of the polyline base origin → axis
    points → tip origin (> 0 for any chain that is not a point)."""
    pts = np.vstack([np.zeros(3), points, tip[:3, 3]])
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def dh_from_axes(
    points: FloatArray,
    directions: FloatArray,
    tip: FloatArray,
    *,
    parallel_tol: float = 1e-10,
) -> DHModel:
    """The modified-DH model of six revolute axes.

    Parameters
    ----------
    points : ndarray, shape (6, 3)
        A point on each joint axis at the zero configuration, in the base frame.
    directions : ndarray, shape (6, 3)
        Unit direction of each axis: a positive joint value turns the links after it
        counter-clockwise about this direction.
    tip : ndarray, shape (4, 4)
        Base-to-tip transform at the zero configuration.
    parallel_tol : float
        Consecutive axes with ``|sin angle| <= parallel_tol`` are modelled as parallel.

    Returns
    -------
    DHModel
        With ``T(q) = base · A_1(q_1 + offset_1) ⋯ A_6(q_6 + offset_6) · tool`` equal to
        the chain's FK for every ``q`` (up to rounding, and to the angle of pairs in
        :attr:`DHModel.snapped`).
    """
    p = np.asarray(points, dtype=np.float64)
    u = np.array([_unit(v) for v in np.asarray(directions, dtype=np.float64)])
    scale = chain_scale(p, tip)
    alpha, a, d, offset = (np.zeros(6) for _ in range(4))
    snapped: list[tuple[int, float]] = []

    # Frame 0: z on axis 1, origin the foot of the base origin, x the base x (or y).
    x_prev = _project(np.array([1.0, 0.0, 0.0]), u[0])
    if np.linalg.norm(x_prev) < 0.5:
        x_prev = _project(np.array([0.0, 1.0, 0.0]), u[0])
    x_prev = _unit(x_prev)
    o_base = _foot(np.zeros(3), p[0], u[0])
    base = _frame(x_prev, u[0], o_base)
    h = o_base  # where the previous common normal meets the current axis
    for i in range(6):
        if i == 5:
            origin = _foot(tip[:3, 3], h, u[5])
            x = _unit(_project(x_prev, u[5]))
        else:
            c = np.cross(u[i], u[i + 1])
            sin = float(np.linalg.norm(c))
            if sin > parallel_tol:
                n = c / sin
                w = p[i + 1] - p[i]
                dist = _clean_length(float(np.dot(w, n)), scale)
                if dist != 0.0:
                    sign = 1.0 if dist > 0 else -1.0
                else:
                    sign = 1.0 if np.dot(n, x_prev) >= 0 else -1.0
                x = sign * n
                origin = p[i] + (np.dot(np.cross(w, u[i + 1]), n) / sin) * u[i]
                link = abs(dist)
            else:
                if sin > 0.0:
                    snapped.append((i, sin))
                origin = h
                v = _project(p[i + 1] - origin, u[i])
                link = _clean_length(float(np.linalg.norm(v)), scale)
                x = _unit(v) if link != 0.0 else _unit(_project(x_prev, u[i]))
            alpha[i + 1] = _clean_angle(
                float(np.arctan2(np.dot(np.cross(u[i], u[i + 1]), x), np.dot(u[i], u[i + 1])))
            )
            a[i + 1] = link
        d[i] = _clean_length(float(np.dot(origin - h, u[i])), scale)
        offset[i] = _clean_angle(_angle_about(x_prev, x, u[i]))
        if i < 5:
            h = _foot(origin + a[i + 1] * x, p[i + 1], u[i + 1])
        x_prev = x
    last = _frame(x_prev, u[5], origin)
    tool = np.eye(4)
    tool[:3, :3] = last[:3, :3].T @ tip[:3, :3]
    tool[:3, 3] = last[:3, :3].T @ (tip[:3, 3] - last[:3, 3])
    return DHModel(alpha, a, d, offset, base, tool, tuple(snapped))
