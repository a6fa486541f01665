"""The :class:`Robot` class: a validated 6R arm and its batch kinematics.

About 600 lines by decision: the class's public surface (construction, parameters,
FK, Jacobians, IK, Cartesian paths) reads in one place; robot files and solution
choice live in the mixins ``_robot_files`` and ``_robot_choice``, validation in
``_validate``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import Robot as _CoreRobot
from ._entry import install_ik
from ._progress import Progress, chunks
from ._robot_choice import NEAREST_CHUNK, Criterion, SolutionChoice
from ._robot_files import RobotFiles
from ._threads import current as _threads
from ._validate import FloatArray, as_joints, as_poses, as_six, as_transform, describe_array
from .ik import IKSolutions

if TYPE_CHECKING:
    from .cartesian import CartesianPath, CartesianResult

Convention = Literal["modified", "standard"]
SolverName = Literal["auto", "spherical", "parallel", "general"]

#: Names of the built-in models (:meth:`Robot.builtin`), as the core defines them.
BUILTIN_MODELS: tuple[str, ...] = _core.BUILTIN_MODELS
#: Length units a robot may declare (:attr:`Robot.length_unit`).
LENGTH_UNITS = ("m", "cm", "mm", "in", "ft")
_BUILTIN_UNITS = {"seed": "mm", "puma560": "m", "ur5": "m", "irb2400": "m"}


class Robot(RobotFiles, SolutionChoice):
    """A serial arm with six revolute joints, defined by a Denavit–Hartenberg table.

    Build one with :meth:`from_dh`, a built-in model (:meth:`seed`, :meth:`puma560`,
    :meth:`ur5`, :meth:`irb2400`), or from a file (:meth:`from_urdf`, :meth:`load`,
    :meth:`from_dict`). Robots are immutable, hashable by identity, and picklable
    (so they travel to dask workers; a pickled robot is rebuilt bit for bit).

    Conventions: joint angles in radians; lengths in the robot's own unit (the seed
    robot is in millimetres, the industrial models in metres); poses are ``(4, 4)``
    row-major homogeneous transforms from the world frame to the tool, i.e.
    ``T = base · A_1(q_1) ⋯ A_6(q_6) · tool``.

    The methods live in three modules, one concept each: this one (construction,
    parameters, FK, IK, Cartesian paths), :mod:`sixr._robot_files` (URDF, JSON/TOML
    documents) and :mod:`sixr._robot_choice` (solution choice).
    """

    __slots__ = ("_core", "_spec")
    _core: _CoreRobot
    # The from_dh arguments as given (base/tool before the core re-orthonormalises
    # them, which is not idempotent in floating point): pickles and robot files
    # rebuild from these, so the rebuilt robot is the same bit for bit.
    _spec: dict[str, Any]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError(
            "build robots with Robot.from_dh(alpha, a, d, ...), a built-in model such as "
            f"Robot.seed() (built-ins: {', '.join(BUILTIN_MODELS)}), Robot.from_urdf(...) "
            "or Robot.load(file)"
        )

    @classmethod
    def _wrap(cls, core: _CoreRobot, spec: dict[str, Any]) -> Robot:
        obj = object.__new__(cls)
        object.__setattr__(obj, "_core", core)
        object.__setattr__(obj, "_spec", spec)
        return obj

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("Robot is immutable; build a new one with Robot.from_dh(...)")

    # ----------------------------------------------------------------- constructors
    @classmethod
    def from_dh(
        cls,
        alpha: npt.ArrayLike,
        a: npt.ArrayLike,
        d: npt.ArrayLike,
        offset: npt.ArrayLike | None = None,
        *,
        convention: Convention = "modified",
        lower: npt.ArrayLike | None = None,
        upper: npt.ArrayLike | None = None,
        vmax: npt.ArrayLike | None = None,
        amax: npt.ArrayLike | None = None,
        base: npt.ArrayLike | None = None,
        tool: npt.ArrayLike | None = None,
        name: str = "custom",
        length_unit: str | None = None,
    ) -> Robot:
        """Define an arm from its DH table.

        Parameters
        ----------
        alpha, a, d : array-like, shape (6,)
            Link twists (radians), link lengths and link offsets (length unit).
            ``convention="modified"`` (Craig): link i is
            ``RotX(alpha[i]) · TransX(a[i]) · RotZ(theta_i) · TransZ(d[i])``, i.e.
            ``alpha[i]``, ``a[i]`` are α_{i-1}, a_{i-1} of the link *before* joint i.
            ``convention="standard"``: link i is
            ``RotZ(theta_i) · TransZ(d[i]) · TransX(a[i]) · RotX(alpha[i])``.
        offset : array-like, shape (6,), optional
            Joint zero offsets (radians): ``theta_i = q_i + offset[i]``.
        lower, upper : array-like, shape (6,), optional
            Joint limits (radians); default unlimited (``-inf``, ``inf``).
        vmax, amax : array-like, shape (6,), optional
            Joint speed (rad/s) and acceleration (rad/s²) limits, each > 0.
        base, tool : array-like, shape (4, 4), optional
            World-to-base and flange-to-tool rigid transforms (default identity).
            Matrices within 1e-6 of rigid are accepted and re-orthonormalised.
        name : str
            Display name.
        length_unit : str, optional
            The unit of ``a``, ``d`` and the base/tool translations, one of
            :data:`LENGTH_UNITS` (recorded, not converted; robot files keep it).

        Raises
        ------
        ValueError
            (``sixr.InvalidRobotError``) naming the bad parameter: wrong length,
            non-finite values, ``lower > upper``, non-rigid base/tool, zero-length arm.
        """
        if convention not in ("modified", "standard"):
            raise ValueError(f"convention: expected 'modified' or 'standard', got {convention!r}")
        if length_unit is not None and length_unit not in LENGTH_UNITS:
            raise ValueError(
                f"length_unit: expected one of {', '.join(LENGTH_UNITS)} (or None), "
                f"got {length_unit!r}"
            )
        spec: dict[str, Any] = {
            "convention": convention,
            "alpha": as_six(alpha, "alpha", 0.0),
            "a": as_six(a, "a", 0.0),
            "d": as_six(d, "d", 0.0),
            "offset": as_six(offset, "offset", 0.0),
            "lower": as_six(lower, "lower", -np.inf),
            "upper": as_six(upper, "upper", np.inf),
            "vmax": None if vmax is None else as_six(vmax, "vmax", 0.0),
            "amax": None if amax is None else as_six(amax, "amax", 0.0),
            "base": as_transform(base, "base"),
            "tool": as_transform(tool, "tool"),
            "name": str(name),
        }
        core = _core.Robot(
            spec["convention"],
            spec["alpha"],
            spec["a"],
            spec["d"],
            spec["offset"],
            spec["lower"],
            spec["upper"],
            spec["vmax"],
            spec["amax"],
            spec["base"],
            spec["tool"],
            spec["name"],
        )
        spec["length_unit"] = length_unit
        return cls._wrap(core, spec)

    @classmethod
    def builtin(cls, name: str) -> Robot:
        """A built-in model by name: one of ``"seed"``, ``"puma560"``, ``"ur5"``, ``"irb2400"``."""
        if not isinstance(name, str):
            raise TypeError(f"name: expected one of {', '.join(BUILTIN_MODELS)}, got {name!r}")
        core = _core.Robot.builtin(name)
        spec: dict[str, Any] = {
            "convention": core.convention,
            "alpha": core.alpha,
            "a": core.a,
            "d": core.d,
            "offset": core.offset,
            "lower": core.lower,
            "upper": core.upper,
            "vmax": core.vmax,
            "amax": core.amax,
            "base": core.base,
            "tool": core.tool,
            "name": core.name,
            "length_unit": _BUILTIN_UNITS.get(name),
        }
        return cls._wrap(core, spec)

    @classmethod
    def seed(cls) -> Robot:
        """The paper's arm (Guo et al., Table I): modified DH, millimetres, its joint ranges."""
        return cls.builtin("seed")

    @classmethod
    def puma560(cls) -> Robot:
        """Puma 560 (Corke's Robotics Toolbox parameters): standard DH, metres."""
        return cls.builtin("puma560")

    @classmethod
    def ur5(cls) -> Robot:
        """Universal Robots UR5 (UR's published DH): standard DH, metres, axes 2–4 parallel."""
        return cls.builtin("ur5")

    @classmethod
    def irb2400(cls) -> Robot:
        """ABB IRB 2400/10 (OPW parameters): modified DH, metres, offsets + spherical wrist."""
        return cls.builtin("irb2400")

    # ------------------------------------------------------------------- parameters
    @property
    def name(self) -> str:
        """Display name."""
        return self._core.name

    @property
    def length_unit(self) -> str | None:
        """Unit of the lengths (``"m"``, ``"mm"``, ... see :data:`LENGTH_UNITS`), or
        None when the robot was defined without one."""
        unit: str | None = self._spec["length_unit"]
        return unit

    @property
    def convention(self) -> Convention:
        """DH convention of :attr:`alpha`, :attr:`a`, :attr:`d`."""
        conv = self._core.convention
        if conv == "standard":
            return "standard"
        return "modified"

    @property
    def alpha(self) -> FloatArray:
        """Link twists, shape (6,), radians (as given, in :attr:`convention`)."""
        return np.array(self._core.alpha)

    @property
    def a(self) -> FloatArray:
        """Link lengths, shape (6,)."""
        return np.array(self._core.a)

    @property
    def d(self) -> FloatArray:
        """Link offsets along the joint axes, shape (6,)."""
        return np.array(self._core.d)

    @property
    def offset(self) -> FloatArray:
        """Joint zero offsets, shape (6,), radians."""
        return np.array(self._core.offset)

    @property
    def lower(self) -> FloatArray:
        """Lower joint limits, shape (6,), radians."""
        return np.array(self._core.lower)

    @property
    def upper(self) -> FloatArray:
        """Upper joint limits, shape (6,), radians."""
        return np.array(self._core.upper)

    @property
    def vmax(self) -> FloatArray | None:
        """Joint speed limits, shape (6,), rad/s, or None."""
        v = self._core.vmax
        return None if v is None else np.array(v)

    @property
    def amax(self) -> FloatArray | None:
        """Joint acceleration limits, shape (6,), rad/s², or None."""
        v = self._core.amax
        return None if v is None else np.array(v)

    @property
    def base(self) -> FloatArray:
        """World-to-base transform, shape (4, 4)."""
        return np.array(self._core.base).reshape(4, 4)

    @property
    def tool(self) -> FloatArray:
        """Flange-to-tool transform, shape (4, 4)."""
        return np.array(self._core.tool).reshape(4, 4)

    @property
    def scale(self) -> float:
        """Length scale ``L = Σ|a| + Σ|d| + |tool translation|``; tolerances on
        positions (IK residuals) are relative to it."""
        return self._core.scale

    # ------------------------------------------------------------------ kinematics
    def fk(
        self, q: npt.ArrayLike, *, out: FloatArray | None = None, progress: Progress = None
    ) -> FloatArray:
        """Forward kinematics.

        Parameters
        ----------
        q : array-like, shape (6,) or (N, 6)
            Joint angles in radians. float64 C-contiguous input is read in place;
            anything else is converted once.

        Returns
        -------
        T : ndarray, shape (4, 4) or (N, 4, 4)
            World-to-tool homogeneous transforms.

        Other parameters
        ----------------
        out : ndarray, shape (N, 4, 4), optional
            Write the poses into this float64 C-contiguous array (and return it)
            instead of allocating one: reusing a buffer saves the cost of faulting in
            fresh memory on repeated large calls.
        progress : bool or callable, optional
            Report progress of a large batch: ``True`` prints a bar to stderr, a
            callable is called as ``progress(done, total)`` after each chunk.

        Raises
        ------
        ValueError
            Wrong shape, or a NaN/inf joint value (the message names the row).

        Notes
        -----
        Batches run multi-threaded in Rust with the GIL released; one float64 ``(6,)``
        ``q`` is computed on the calling thread (a fraction of a microsecond, the
        batch kernel's values bit for bit). Do not read or mutate ``q`` or ``out``
        from another thread during the call.
        """
        if out is None and not progress:
            # One float64 (6,) array: solved on the calling thread, no conversion.
            T1 = self._core.fk_one(q)
            if T1 is not None:
                return T1
        qs, single = as_joints(q)
        if out is not None:
            want = (qs.shape[0], 4, 4)
            if not (
                isinstance(out, np.ndarray)
                and out.shape == want
                and out.dtype == np.float64
                and out.flags.c_contiguous
            ):
                raise ValueError(
                    f"out: expected a C-contiguous float64 array of shape {want}, got "
                    + describe_array(out)
                )
        if not progress:
            T = self._core.fk(qs, out, _threads())
            return T[0] if single else T
        T = np.empty((qs.shape[0], 4, 4)) if out is None else out
        for sl in chunks(qs.shape[0], progress, "sixr fk"):
            self._core.fk(qs[sl], T[sl], _threads())
        return T[0] if single else T

    def jacobian(self, q: npt.ArrayLike) -> FloatArray:
        """Geometric Jacobian of the tool point, in the world frame.

        Parameters
        ----------
        q : array-like, shape (6,) or (N, 6)
            Joint angles in radians.

        Returns
        -------
        J : ndarray, shape (6, 6) or (N, 6, 6)
            Rows 0–2: linear velocity of the tool origin (length unit per rad);
            rows 3–5: angular velocity (rad/rad). Column j belongs to joint j, so
            ``[v; ω] = J @ qdot``.
        """
        qs, single = as_joints(q)
        J = self._core.jacobian(qs, _threads())
        return J[0] if single else J

    @property
    def solver(self) -> str:
        """The IK solver ``solver="auto"`` uses: ``"spherical"``, ``"parallel"`` or
        ``"general"`` — the fastest exact one for this geometry (classified when the
        robot is built; nearly-special calibrated arms are ``"general"``)."""
        return self._core.auto_solver

    @property
    def solvers(self) -> tuple[str, ...]:
        """All IK solvers that apply to this robot, fastest first."""
        return tuple(self._core.solvers)

    def ik(
        self,
        T: npt.ArrayLike,
        solver: SolverName = "auto",
        *,
        q_ref: npt.ArrayLike | None = None,
        approximate: bool = False,
        max_deviation: float | None = None,
        polish: bool = True,
        progress: Progress = None,
    ) -> IKSolutions:
        """Every joint vector that reaches the pose(s) ``T``.

        Parameters
        ----------
        T : array-like, shape (4, 4) or (N, 4, 4)
            World-to-tool homogeneous transforms. Rows that are not finite rigid
            transforms (within 1e-6) get ``Status.INVALID``; the rest are solved.
        solver : {"auto", "spherical", "parallel", "general"}
            ``"auto"`` uses :attr:`solver`. Forcing a closed form that does not apply
            raises ``ValueError``.
        q_ref : array-like, shape (6,) or (N, 6), optional
            Reference joint vector(s): at singular poses, where a continuum of
            solutions exists (e.g. θ5 = 0: only θ4 + θ6 is fixed), the representative
            takes the reference's value for the free joint (else its zero).
        approximate : bool
            For poses out of reach, return the nearest reachable configurations
            (local minima of the pose error) with ``Status.APPROXIMATE``; their
            ``residual`` is the deviation.
        max_deviation : float, optional
            Largest accepted deviation (length unit) in approximate mode.
        polish : bool
            Newton-polish solutions whose residual exceeds 1e-13·L (default True).
        progress : bool or callable, optional
            Report progress of a large batch: ``True`` prints a bar to stderr, a
            callable is called as ``progress(done, total)`` after each chunk.

        Returns
        -------
        IKSolutions
            ``q (N, K, 6)`` NaN-padded, ``valid``, ``count``, ``residual``, ``status``,
            ``singular``, ``within_limits``, ``approximate``. ``K`` is 8 for the closed
            forms, 16 for the general solver.

        Notes
        -----
        Slots of the spherical-wrist solver are branches, stable across calls:
        ``slot = 4·b1 + 2·b2 + b3`` with ``b3`` the wrist flip (0: θ5 ≥ 0), ``b2`` the
        θ3 ("elbow") root and ``b1`` the other arm root (θ1, "shoulder", for arms
        with parallel axes 2 and 3 such as the Puma and ABB/KUKA types; θ2 for arms
        whose axes 1 and 2 meet, such as the seed robot). Slots of the three-parallel-axes
        solver (UR type): ``slot = 4·b1 + 2·b5 + b3`` with ``b1`` the shoulder (θ1 root),
        ``b5`` the wrist (0: sin θ5 ≥ 0) and ``b3`` the elbow (0: θ3 ≥ 0); for arms with
        a link length between axes 5 and 6 (``a5 ≠ 0``, none of the URs) θ1 solves a
        quartic and ``slot = 2·k + b3`` with ``k`` the index of the θ1 roots in ascending
        order. A path can follow one branch by slot. Joint values are in (−π, π];
        :attr:`IKSolutions.within_limits` checks the limits with 2π wrap. Slots of the
        general solver (16) have no branch meaning: valid solutions first, sorted by
        q1, then q2, …; in approximate mode sorted by deviation, smallest first.
        """
        if max_deviation is None:
            # One float64 (4, 4) pose (and q_ref None or float64 (6,)): the fast path
            # of the binding, which returns None for any other input.
            sol = self._core.ik_one(T, solver, q_ref, approximate, polish)
            if sol is not None:
                return sol
        poses, single = as_poses(T)
        ref = None
        if q_ref is not None:
            ref, _ = as_joints(q_ref, "q_ref")
            if ref.shape[0] not in (1, poses.shape[0]):
                raise ValueError(
                    f"q_ref: expected shape (6,) or ({poses.shape[0]}, 6), got {ref.shape}"
                )
        dev = np.inf if max_deviation is None else float(max_deviation)
        if single:
            return self._core.ik_pose(poses, solver, ref, approximate, dev, polish)
        opts = (approximate, dev, polish, _threads())
        if not progress:
            return self._core.ik(poses, solver, ref, *opts)
        parts: list[IKSolutions] = []
        for sl in chunks(poses.shape[0], progress, "sixr ik"):
            r = None if ref is None else (ref if ref.shape[0] == 1 else ref[sl])
            parts.append(self._core.ik(poses[sl], solver, r, *opts))
        # One result per chunk (`chunks` yields at least one): joined field by field.
        return IKSolutions._make(
            v if name == "solver" else np.concatenate([getattr(p, name) for p in parts])
            for name, v in zip(IKSolutions._fields, parts[0], strict=True)
        )

    def cartesian_path(
        self,
        poses: npt.ArrayLike | CartesianPath,
        q_start: npt.ArrayLike | None = None,
        *,
        blend: npt.ArrayLike = 0.0,
        max_step: float | None = None,
        max_rot_step: float | None = None,
        tolerance: float | None = None,
        weights: npt.ArrayLike | None = None,
        solver: SolverName = "auto",
        speed: float | None = None,
        continuity: float = 0.3,
        floor: float = 1e-5,
        max_rounds: int = 48,
        rate_threshold: float = 20.0,
        singular_sigma: float = 1e-2,
    ) -> CartesianResult:
        """Follow a Cartesian path: straight lines (slerp orientation) through poses,
        one continuous IK branch sequence chosen globally, and a diagnosis.

        Parameters
        ----------
        poses : array-like, shape (P, 4, 4), or CartesianPath
            Start, via poses and goal (P ≥ 2), or a prepared
            :class:`sixr.cartesian.CartesianPath` (e.g. with per-via blends).
        q_start : array-like, shape (6,), optional
            The arm's configuration at the first pose: the sequence starts in its
            branch and 2π-equivalent. FK(q_start) must be the first pose (within
            1e-6·L). Without it the cheapest start is chosen.
        blend : float or array-like, shape (P − 2,)
            Blend radius at the via poses (combined length; see
            :class:`~sixr.cartesian.CartesianPath`); 0 passes through them.
        max_step, max_rot_step : float, optional
            Largest position step (length unit; default 1% of :attr:`scale`) and
            rotation step (rad; default 0.01) between the initial samples.
        tolerance : float, optional
            Largest combined distance (position + L·angle) of the joint-space midpoint
            between two samples from the path (default 1e-4·L); wider gaps are bisected.
        weights : array-like, shape (6,), optional
            Per-joint weights of the joint distance the search minimises (default 1).
        solver : {"auto", "spherical", "parallel", "general"}
            IK solver, as in :meth:`ik` (all samples are solved in batch calls).
        speed : float, optional
            Nominal tool speed (combined length unit/s) for the diagnosis: joint rates
            are compared with :attr:`vmax` at this speed, and, where the robot has
            speed limits, a branch sequence within them is preferred.
        continuity : float
            Continuity bound β (rad) at a gap of 1% of :attr:`scale`; a gap of combined
            length Δλ allows joint steps up to ``β·√(Δλ / 0.01 L)`` (< π).
        floor : float
            Smallest gap the bisection makes, as a fraction of 0.01·L.
        max_rounds : int
            Most refinement rounds (each one batch IK call).
        rate_threshold : float
            A joint moving faster than ``rate_threshold`` rad per L of tool travel
            marks a near-singular stretch.
        singular_sigma : float
            σ_min of the scaled Jacobian below which a break counts as a flip at a
            singularity.

        Returns
        -------
        sixr.cartesian.CartesianResult
            ``q (M, 6)``, ``s (M,)``, ``slot``, ``status``, ``cost``, ``problems``
            (unreachable, near-singular, branch, joint-limit records with locations
            and sizes), ``ok``, and ``retime(vmax=, amax=)`` for the time-optimal
            motion.

        Notes
        -----
        The search and the re-timing run in Rust; see :mod:`sixr.cartesian` and
        docs/cartesian.md for the algorithms and their guarantees.
        """
        from .cartesian import plan

        return plan(
            self,
            poses,
            q_start,
            blend=blend,
            max_step=max_step,
            max_rot_step=max_rot_step,
            tolerance=tolerance,
            weights=weights,
            solver=solver,
            speed=speed,
            continuity=continuity,
            floor=floor,
            max_rounds=max_rounds,
            rate_threshold=rate_threshold,
            singular_sigma=singular_sigma,
        )

    # ----------------------------------------------------------------- python glue
    def spec(self) -> dict[str, Any]:
        """The keyword arguments of :meth:`from_dh` that rebuild this robot bit for bit.

        ``base`` and ``tool`` are the matrices as given (:attr:`base` and :attr:`tool`
        are them re-orthonormalised by the core, which can differ in the last bits).
        """
        s = self._spec
        return {
            "alpha": np.array(s["alpha"]),
            "a": np.array(s["a"]),
            "d": np.array(s["d"]),
            "offset": np.array(s["offset"]),
            "convention": s["convention"],
            "lower": np.array(s["lower"]),
            "upper": np.array(s["upper"]),
            "vmax": None if s["vmax"] is None else np.array(s["vmax"]),
            "amax": None if s["amax"] is None else np.array(s["amax"]),
            "base": np.array(s["base"]).reshape(4, 4),
            "tool": np.array(s["tool"]).reshape(4, 4),
            "name": s["name"],
            "length_unit": s["length_unit"],
        }

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.spec(),))

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, convention={self.convention!r})"


def _rebuild(spec: dict[str, Any]) -> Robot:
    return Robot.from_dh(**spec)


# `robot.ik(T)` through a C-level method descriptor (sixr._entry; the method above
# stays the documented general path, `Robot._ik`).
install_ik(Robot)


__all__ = [
    "BUILTIN_MODELS",
    "LENGTH_UNITS",
    "NEAREST_CHUNK",
    "Convention",
    "Criterion",
    "Robot",
    "SolverName",
]
