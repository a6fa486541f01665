"""``sixr.reference``: a readable, vectorised pure-numpy implementation of sixr.

Same signatures and contracts as the compiled kernels, written for clarity, not speed.
The test suite compares the Rust core against it, and the benchmarks use it as the
baseline. Functions take the robot as their first argument: ``reference.fk(robot, q)``
is the reference of ``robot.fk(q)``, ``reference.ik(robot, T)`` of
``robot.ik(T, solver="spherical")``.
"""

from . import cartesian, traj
from .fk import fk, frames, jacobian, link_transforms
from .ik import arm_case, ik, modified_chain, residual
from .ik_parallel import ik_parallel

__all__ = [
    "arm_case",
    "cartesian",
    "fk",
    "frames",
    "ik",
    "ik_parallel",
    "jacobian",
    "link_transforms",
    "modified_chain",
    "residual",
    "traj",
]
