"""sixr: kinematics and path planning of six-revolute-joint robot arms.

Batch forward kinematics and Jacobians on numpy arrays, computed by a multi-threaded
Rust core. Angles are radians, lengths are in the robot's own unit, poses are
``(4, 4)`` homogeneous transforms (``(N, 4, 4)`` for batches).

>>> import numpy as np, sixr
>>> robot = sixr.Robot.seed()
>>> T = robot.fk(np.radians([0, 0, 30, 30, 30, 0]))
>>> T.shape
(4, 4)
"""

from . import cartesian, reference, stream, traj
from ._core import InvalidRobotError, KinematicsError
from ._core import __version__ as __version__
from ._threads import threads
from .ik import IKSolutions, Selection, Status
from .robot import BUILTIN_MODELS, Robot

__all__ = [
    "BUILTIN_MODELS",
    "IKSolutions",
    "InvalidRobotError",
    "KinematicsError",
    "Robot",
    "Selection",
    "Status",
    "__version__",
    "cartesian",
    "plot",
    "reference",
    "stream",
    "testing",
    "threads",
    "traj",
]


def __getattr__(name: str) -> object:
    # sixr.plot needs matplotlib (the "plot" extra) and sixr.testing is for tests:
    # import them only when asked for.
    if name in ("plot", "testing"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'sixr' has no attribute {name!r}")
