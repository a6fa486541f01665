"""Plots of joint trajectories: profiles like the paper's Fig. 3, and comparisons.

Needs matplotlib, the ``plot`` extra: ``pip install "sixr[plot]"``. This module imports
without it; the functions raise ``ImportError`` naming the extra. Figures are built
with :class:`matplotlib.figure.Figure` directly (no pyplot, no global state, no GUI
backend), so they work in scripts, servers and notebooks alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from .traj import Sample

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .cartesian import CartesianResult

__all__ = ["cartesian", "compare", "paper_comparison", "profiles"]

INSTALL_HINT = 'sixr.plot needs matplotlib; install the plot extra: pip install "sixr[plot]"'


class _Sampled(Protocol):
    @property
    def duration(self) -> float: ...
    def sample(self, t: Any) -> Sample: ...


def _figure(**kwargs: Any) -> Figure:
    try:
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - exercised by hiding matplotlib
        raise ImportError(INSTALL_HINT) from e
    return Figure(**kwargs)


def _units(degrees: bool) -> tuple[float, list[str]]:
    u = "°" if degrees else "rad"
    scale = 180.0 / np.pi if degrees else 1.0
    return scale, [
        f"position [{u}]",
        f"velocity [{u}/s]",
        f"acceleration [{u}/s²]",
        f"jerk [{u}/s³]",
    ]


def profiles(
    traj: _Sampled,
    *,
    joints: Sequence[int] | None = None,
    degrees: bool = False,
    jerk: bool = False,
    samples: int = 601,
    title: str | None = None,
) -> Figure:
    """Position, velocity and acceleration (and jerk) against time, one line per joint.

    Parameters
    ----------
    traj : Trajectory
        Anything with ``duration`` and ``sample(t)`` (also reference trajectories).
    joints : sequence of int, optional
        Joints to draw (default all).
    degrees : bool
        Label and scale angles in degrees (the trajectory itself is in radians).
    jerk : bool
        Add a fourth panel with the jerk.
    samples : int
        Number of time samples.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Save it with ``fig.savefig(path)``.
    """
    scale, labels = _units(degrees)
    rows = 4 if jerk else 3
    fig = _figure(figsize=(7.5, 2.2 * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, 1, sharex=True)
    t = np.linspace(0.0, traj.duration, samples)
    s = traj.sample(t)
    series = [s.q, s.qd, s.qdd, s.qddd][:rows]
    cols = range(s.q.shape[1]) if joints is None else joints
    for ax, y, lab in zip(axes, series, labels, strict=False):
        for j in cols:
            ax.plot(t, y[:, j] * scale, label=f"joint {j + 1}")
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    breaks = getattr(traj, "breakpoints", None)
    if breaks is not None:
        for ax in axes:
            for b in np.asarray(breaks)[1:-1]:
                ax.axvline(b, color="0.6", lw=0.6, ls=":")
    axes[-1].set_xlabel("time [s]")
    if len(list(cols)) > 1:
        axes[0].legend(fontsize="small", ncols=min(6, len(list(cols))))
    fig.suptitle(title or f"{getattr(traj, 'method', 'trajectory')} profiles")
    return fig


def compare(
    trajs: Sequence[_Sampled],
    labels: Sequence[str] | None = None,
    *,
    joint: int = 0,
    degrees: bool = False,
    samples: int = 601,
    title: str | None = None,
) -> Figure:
    """Overlay the position, velocity and acceleration of several trajectories.

    Parameters
    ----------
    trajs : sequence of Trajectory
        The trajectories (same joint count; durations may differ).
    labels : sequence of str, optional
        Legend labels (default: each trajectory's ``method``). The peak speed and
        acceleration of the drawn joint are appended.
    joint : int
        The joint to draw.
    degrees : bool
        Label and scale angles in degrees.
    samples : int
        Number of time samples per trajectory.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if labels is not None and len(labels) != len(trajs):
        raise ValueError(f"labels: expected {len(trajs)} labels, got {len(labels)}")
    scale, names = _units(degrees)
    unit = "°" if degrees else "rad"
    fig = _figure(figsize=(8.0, 7.6), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for i, tr in enumerate(trajs):
        t = np.linspace(0.0, tr.duration, samples)
        s = tr.sample(t)
        name = labels[i] if labels is not None else getattr(tr, "method", f"trajectory {i}")
        vpk = float(np.max(np.abs(s.qd[:, joint]))) * scale
        apk = float(np.max(np.abs(s.qdd[:, joint]))) * scale
        label = f"{name}: peak {vpk:.3g} {unit}/s, {apk:.3g} {unit}/s²"
        for ax, y in zip(axes, (s.q, s.qd, s.qdd), strict=True):
            line = ax.plot(t, y[:, joint] * scale, lw=1.8, label=label)[0]
        # Mark accelerations that jump from or to rest at the ends.
        color = line.get_color()
        for te, ae in ((0.0, s.qdd[0, joint]), (tr.duration, s.qdd[-1, joint])):
            if abs(ae) > 1e-9:
                axes[2].plot([te, te], [0.0, ae * scale], color=color, lw=1.0, ls="--")
                axes[2].plot([te], [ae * scale], "o", color=color, ms=4)
    for i, (ax, lab) in enumerate(zip(axes, names, strict=False)):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        if i > 0:
            ax.axhline(0.0, color="0.3", lw=0.6)
    axes[0].legend(fontsize="small", loc="upper left")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or f"joint {joint + 1}: position, velocity, acceleration")
    return fig


def paper_comparison(path: str | Path = "traj_comparison.png", *, dpi: int = 130) -> Path:
    """The paper's move, 10° → 70° in 3 s, planned with the cubic (eqs. (31)–(33)),
    the B-spline (:func:`sixr.traj.bspline_move`) and the hybrid (improved) method,
    drawn like Fig. 3 and saved as a PNG.

    Parameters
    ----------
    path : str or Path
        Output file (PNG).
    dpi : int
        Resolution.

    Returns
    -------
    Path
        The written file.
    """
    from . import traj

    q0, qf, T = np.radians(10.0), np.radians(70.0), 3.0
    trajs = [traj.cubic(q0, qf, T), traj.bspline_move(q0, qf, T), traj.hybrid(q0, qf, T)]
    labels = ["cubic", "B-spline", "hybrid (improved)"]
    fig = compare(
        trajs,
        labels,
        degrees=True,
        title="10° → 70° in 3 s: cubic vs B-spline vs hybrid "
        "(dashed: acceleration jumps at the ends)",
    )
    out = Path(path)
    fig.savefig(out, dpi=dpi)
    return out


#: Shading of the problem kinds in :func:`cartesian`.
PROBLEM_COLOURS = {
    "unreachable": "tab:red",
    "near-singular": "tab:orange",
    "branch": "tab:purple",
    "joint limit": "gold",
}


def cartesian(
    res: CartesianResult,
    *,
    degrees: bool = False,
    tool_path: bool = True,
    title: str | None = None,
) -> Figure:
    """Joint angles and rates against the path parameter, problem stretches shaded,
    and (optionally) the 3D tool path.

    Parameters
    ----------
    res : sixr.cartesian.CartesianResult
        A result of :meth:`sixr.Robot.cartesian_path`.
    degrees : bool
        Angles in degrees.
    tool_path : bool
        Add a 3D panel with the tool positions (samples coloured by status, the
        path's poses marked).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Rates are joint speeds (per second) at the result's nominal ``speed``, else
        per length unit of tool travel, on a log scale (singular spikes span
        decades).
    """
    scale = 180.0 / np.pi if degrees else 1.0
    u = "°" if degrees else "rad"
    fig = _figure(figsize=(11.0 if tool_path else 7.5, 6.4), layout="constrained")
    if tool_path:
        grid = fig.add_gridspec(2, 2, width_ratios=[1.5, 1.0])
        ax_q = fig.add_subplot(grid[0, 0])
        ax_r = fig.add_subplot(grid[1, 0], sharex=ax_q)
        ax_3d = fig.add_subplot(grid[:, 1], projection="3d")
    else:
        ax_q, ax_r = fig.subplots(2, 1, sharex=True)
    s = res.s
    length = res.path.length
    if res.speed is not None:
        rate = np.abs(res.rates) * (res.speed / length) * scale
        rate_label = f"|joint speed| [{u}/s] at {res.speed:g}/s"
    else:
        rate = np.abs(res.rates) / length * scale
        rate_label = f"|dq/dλ| [{u} per length unit]"
    for j in range(6):
        ax_q.plot(s, res.q[:, j] * scale, lw=1.2, label=f"joint {j + 1}")
        ax_r.plot(s, np.where(rate[:, j] > 0, rate[:, j], np.nan), lw=1.0)
    vmax = res.robot.vmax
    if vmax is not None and res.speed is not None:
        for j in range(6):
            ax_r.axhline(vmax[j] * scale, color=f"C{j}", lw=0.6, ls="--")
    ax_r.set_yscale("log")
    seen: set[str] = set()
    for p in res.problems:
        colour = PROBLEM_COLOURS.get(p.kind, "0.5")
        label = None if p.kind in seen else p.kind
        seen.add(p.kind)
        for ax in (ax_q, ax_r):
            a, b = p.s
            if b - a < 2e-3:  # keep point-like stretches visible
                a, b = a - 1e-3, b + 1e-3
            ax.axvspan(a, b, color=colour, alpha=0.25, lw=0, label=label if ax is ax_q else None)
    ax_q.set_ylabel(f"joint angle [{u}]")
    ax_r.set_ylabel(rate_label)
    ax_r.set_xlabel("path parameter s")
    for ax in (ax_q, ax_r):
        ax.grid(True, alpha=0.3)
    ax_q.legend(fontsize="small", ncols=4, loc="best")
    if tool_path:
        xyz = res.poses[:, :3, 3]
        ax_3d.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color="0.4", lw=1.0)
        for kind, colour in PROBLEM_COLOURS.items():
            mask = np.zeros(s.shape[0], bool)
            for pr in res.problems:
                if pr.kind == kind:
                    mask[pr.samples[0] : pr.samples[1] + 1] = True
            if mask.any():
                ax_3d.scatter(
                    xyz[mask, 0], xyz[mask, 1], xyz[mask, 2], color=colour, s=6, label=kind
                )
        v = res.path.poses[:, :3, 3]
        ax_3d.scatter(v[:, 0], v[:, 1], v[:, 2], color="k", marker="^", s=25, label="poses")
        ax_3d.set_xlabel("x")
        ax_3d.set_ylabel("y")
        ax_3d.set_zlabel("z")
        ax_3d.legend(fontsize="small", loc="upper left")
        ax_3d.set_title("tool path")
    status = "ok" if res.ok else f"{len(res.problems)} problem(s)"
    fig.suptitle(title or f"Cartesian path on {res.robot.name}: {status}")
    return fig
