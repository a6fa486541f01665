"""Joint-space trajectories (the paper's section III), sampled in Rust.

Every method returns a :class:`Trajectory`: one exact piecewise polynomial per joint
on breakpoints shared by all joints (so all joints of a move share its duration).

>>> import numpy as np, sixr
>>> tr = sixr.traj.cubic(np.radians(10), np.radians(70), 3.0)   # the paper's example
>>> s = tr.sample(np.linspace(0, 3, 7))
>>> s.q.shape, round(float(np.degrees(s.qd).max()), 9)          # (M, n), peak 30 °/s
((7, 1), 30.0)

Methods: :func:`cubic` (eqs. (31)–(33)), :func:`quintic`, :func:`via_cubic` (the
three ways of choosing via velocities), :func:`lspb` and :func:`via_lspb` (linear
segments with parabolic blends), :func:`bspline` (interpolating or control-point
B-splines), :func:`bspline_move` (the B-spline point-to-point move the paper
contrasts with the cubic) and :func:`hybrid` (the paper's improved method, made
precise). Limits: :meth:`Trajectory.check` and :meth:`Trajectory.scaled`.

Conventions: times in seconds from 0 to ``duration``; joint values in radians (any
unit works: derivatives are in that unit per second); per-joint arrays have shape
``(n,)`` for any number of joints n (a scalar means one joint); point lists ``(K, n)``.

Layout (everything public is imported from ``sixr.traj``; the modules are private):

* ``_trajectory``: :class:`Trajectory` (piecewise-polynomial form, sampling, peaks,
  limit check, re-timing) and :class:`Sample`;
* ``_limits``: :class:`Limits`, :class:`LimitReport`, :class:`KindReport`;
* ``_point_to_point``: :func:`cubic`, :func:`quintic`, :func:`lspb`;
* ``_via``: :func:`via_cubic`, :func:`via_lspb`;
* ``_bspline``: :func:`bspline`, :func:`bspline_move`;
* ``_hybrid``: :func:`hybrid`, :func:`hybrid_timing`, :class:`HybridTiming`;
* ``_inputs``: the input checks shared with :mod:`sixr.reference.traj`.
"""

from ._bspline import bspline, bspline_move
from ._hybrid import HybridTiming, hybrid, hybrid_timing
from ._limits import KindReport, LimitReport, Limits
from ._point_to_point import cubic, lspb, quintic
from ._trajectory import Sample, Trajectory
from ._via import via_cubic, via_lspb

__all__ = [
    "HybridTiming",
    "KindReport",
    "LimitReport",
    "Limits",
    "Sample",
    "Trajectory",
    "bspline",
    "bspline_move",
    "cubic",
    "hybrid",
    "hybrid_timing",
    "lspb",
    "quintic",
    "via_cubic",
    "via_lspb",
]

# The public names report this module as theirs (in help(), reprs and pickles, as
# before the split), not the private module that defines them.
for _name in __all__:
    globals()[_name].__module__ = __name__
del _name
