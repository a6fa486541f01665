"""Type stub of the compiled module ``sixr._core`` (Rust, pyo3).

Called directly, these functions accept only float64 C-contiguous numpy arrays of
the exact shape; :mod:`sixr` converts other inputs first.
"""

from typing import final

import numpy as np
import numpy.typing as npt

from .ik import IKSolutions

__version__: str
#: ``sixr.Status`` codes by member name (the core's ``ik::Status``).
STATUS_CODES: dict[str, int]
#: Bits of the per-slot flag byte by name (the core's ``ik::flags``).
FLAG_BITS: dict[str, int]
#: Names of the built-in robot models (the core's ``models::NAMES``).
BUILTIN_MODELS: tuple[str, ...]

class KinematicsError(ValueError): ...
class InvalidRobotError(KinematicsError): ...

@final
class Robot:
    def __new__(
        cls,
        convention: str,
        alpha: list[float],
        a: list[float],
        d: list[float],
        offset: list[float],
        lower: list[float],
        upper: list[float],
        vmax: list[float] | None,
        amax: list[float] | None,
        base: list[float],
        tool: list[float],
        name: str,
    ) -> Robot: ...
    @staticmethod
    def builtin(name: str) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def convention(self) -> str: ...
    @property
    def alpha(self) -> list[float]: ...
    @property
    def a(self) -> list[float]: ...
    @property
    def d(self) -> list[float]: ...
    @property
    def offset(self) -> list[float]: ...
    @property
    def lower(self) -> list[float]: ...
    @property
    def upper(self) -> list[float]: ...
    @property
    def vmax(self) -> list[float] | None: ...
    @property
    def amax(self) -> list[float] | None: ...
    @property
    def base(self) -> list[float]: ...
    @property
    def tool(self) -> list[float]: ...
    @property
    def scale(self) -> float: ...
    @property
    def solvers(self) -> list[str]: ...
    @property
    def auto_solver(self) -> str: ...
    @property
    def spherical_case(self) -> str | None: ...
    def fk(
        self,
        q: npt.NDArray[np.float64],
        out: npt.NDArray[np.float64] | None = None,
        threads: int | None = None,
    ) -> npt.NDArray[np.float64]: ...
    def ik(
        self,
        t: npt.NDArray[np.float64],
        solver: str,
        q_ref: npt.NDArray[np.float64] | None = None,
        approximate: bool = False,
        max_deviation: float = ...,
        polish: bool = True,
        threads: int | None = None,
    ) -> IKSolutions: ...
    def ik_pose(
        self,
        t: npt.NDArray[np.float64],
        solver: str,
        q_ref: npt.NDArray[np.float64] | None = None,
        approximate: bool = False,
        max_deviation: float = ...,
        polish: bool = True,
    ) -> IKSolutions: ...
    def ik_one(
        self,
        t: object,
        solver: object,
        q_ref: object,
        approximate: object,
        polish: object,
    ) -> IKSolutions | None: ...
    def fk_one(self, q: object) -> npt.NDArray[np.float64] | None: ...
    def jacobian(
        self, q: npt.NDArray[np.float64], threads: int | None = None
    ) -> npt.NDArray[np.float64]: ...

def ik_entry(cls: type, text_signature: str, doc: str) -> object: ...
def thread_count(threads: int | None = None) -> int: ...
def panic_guard_check(panic: bool, attached: bool = False) -> int: ...
def select(
    q: npt.NDArray[np.float64],
    flags: npt.NDArray[np.uint8],
    q_ref: npt.NDArray[np.float64],
    sequential: bool,
    criterion: str,
    params: list[float],
    lower: list[float] | None = None,
    upper: list[float] | None = None,
    threads: int | None = None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...

_KindTuple = tuple[int, float, int, float, float, float, list[float]]

@final
class Trajectory:
    def __new__(
        cls, breaks: npt.NDArray[np.float64], coefs: npt.NDArray[np.float64]
    ) -> Trajectory: ...
    @property
    def duration(self) -> float: ...
    @property
    def n_joints(self) -> int: ...
    @property
    def order(self) -> int: ...
    @property
    def breaks(self) -> npt.NDArray[np.float64]: ...
    @property
    def coefs(self) -> npt.NDArray[np.float64]: ...
    def sample(
        self, t: npt.NDArray[np.float64], threads: int | None = None
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
    ]: ...
    def positions(
        self, t: npt.NDArray[np.float64], threads: int | None = None
    ) -> npt.NDArray[np.float64]: ...
    def sample_into(
        self,
        t: npt.NDArray[np.float64],
        q: npt.NDArray[np.float64],
        qd: npt.NDArray[np.float64],
        qdd: npt.NDArray[np.float64],
        qddd: npt.NDArray[np.float64],
        threads: int | None = None,
    ) -> None: ...
    def peaks(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def jumps(self) -> list[float]: ...
    def check(
        self,
        vmax: list[float] | None = None,
        amax: list[float] | None = None,
        jmax: list[float] | None = None,
    ) -> tuple[list[_KindTuple | None], float]: ...
    def scaled(
        self,
        vmax: list[float] | None = None,
        amax: list[float] | None = None,
        jmax: list[float] | None = None,
    ) -> tuple[Trajectory, float]: ...
    def time_scaled(self, factor: float) -> Trajectory: ...

_F = npt.NDArray[np.float64]

def traj_cubic(q0: _F, qf: _F, duration: float, v0: _F, vf: _F) -> Trajectory: ...
def traj_quintic(q0: _F, qf: _F, duration: float, v0: _F, vf: _F, a0: _F, af: _F) -> Trajectory: ...
def traj_via_cubic(
    points: _F, times: _F, mode: str, velocities: _F | None, bc: str, v0: _F, vf: _F
) -> Trajectory: ...
def traj_lspb(q0: _F, qf: _F, duration: float, blend: float) -> Trajectory: ...
def traj_via_lspb(points: _F, times: _F, blend: float) -> Trajectory: ...
def traj_bspline_interp(
    points: _F, times: _F, degree: int, v0: _F, vf: _F, a0: _F, af: _F
) -> Trajectory: ...
def traj_bspline_control(points: _F, breaks: _F, degree: int) -> Trajectory: ...
def traj_hybrid(q0: _F, qf: _F, duration: float, switch: float, blend: float) -> Trajectory: ...
def traj_hybrid_timing(
    duration: float, switch: float, blend: float
) -> tuple[float, float, float, float]: ...

# --------------------------------------------------------------- Cartesian paths
def cartesian_sample(
    vertex_lam: _F, seg_len: _F, poses: _F, dp: _F, w: _F, blend: _F, s: _F
) -> _F: ...
def cartesian_deviation(a: _F, b: _F, rotation_length: float) -> _F: ...
def cartesian_midpoint_deviation(
    robot: Robot,
    vertex_lam: _F,
    seg_len: _F,
    poses: _F,
    dp: _F,
    w: _F,
    blend: _F,
    s: _F,
    q: _F,
    gaps: npt.NDArray[np.int64],
    rotation_length: float,
) -> _F: ...
def cartesian_rates(s: _F, q: _F, gap: npt.NDArray[np.uint8]) -> _F: ...
def cartesian_rate_ratio(
    rates: _F,
    per_length: float,
    threshold: float,
    speed_per_length: float | None = None,
    vmax: _F | None = None,
) -> tuple[_F, _F]: ...
def cartesian_follow(
    q: _F,
    valid: npt.NDArray[np.uint8],
    bound: _F,
    lower: list[float],
    upper: list[float],
    weights: list[float],
    start: list[float] | None = None,
    start_tolerance: float = 1e-6,
) -> tuple[_F, npt.NDArray[np.int64], npt.NDArray[np.uint8], _F, float, int, int, bool]: ...
def cartesian_retime(
    s: _F,
    q: _F,
    sub: npt.NDArray[np.uint64] | None,
    vmax: list[float],
    amax: list[float],
    sd_max: float,
    stages: int | None = None,
) -> tuple[_F, _F, _F, _F, Trajectory, Trajectory, float]: ...
