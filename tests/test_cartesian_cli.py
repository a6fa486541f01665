"""``sixr plan``, ``sixr.plot.cartesian`` and the demo's Cartesian section."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sixr
from sixr.cli import main


def test_plan_between_joint_vectors_prints_ok_and_writes_a_png(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "plan.png"
    rc = main(
        ["plan", "--start", "10", "20", "40", "30", "50", "20", "--goal", "15", "25", "45",
         "30", "50", "20", "--degrees", "--plot", str(png)]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0 and "ok: one continuous branch sequence" in out
    assert png.stat().st_size > 10_000


def test_plan_from_a_pose_file_reports_the_problem(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The seed robot's reach test line: out of reach after ρ = 583.7 mm.
    T = np.stack([np.eye(4), np.eye(4)])
    T[:, :3, :3] = np.diag([1.0, -1.0, -1.0])
    T[0, :3, 3], T[1, :3, 3] = (300.0, 0.0, 186.5), (700.0, 0.0, 186.5)
    f = tmp_path / "poses.csv"
    np.savetxt(f, T.reshape(2, 16), delimiter=",")
    rc = main(["plan", "--robot", "seed", "--poses", str(f)])
    out = capsys.readouterr().out
    assert rc == 1 and "out of reach for s = 0.709" in out


def test_plan_rejects_contradictory_input(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["plan", "--start", "0", "0", "0", "0", "0", "0"])
    assert rc == 2 and "--goal" in capsys.readouterr().err


def test_plot_shades_the_problems_and_draws_the_tool_path() -> None:
    pytest.importorskip("matplotlib")
    from sixr.plot import PROBLEM_COLOURS, cartesian

    robot = sixr.Robot.seed()
    T = np.stack([np.eye(4), np.eye(4)])
    T[:, :3, :3] = np.diag([1.0, -1.0, -1.0])
    T[0, :3, 3], T[1, :3, 3] = (300.0, 0.0, 186.5), (700.0, 0.0, 186.5)
    res = robot.cartesian_path(T)
    fig = cartesian(res)
    ax_q, ax_r, ax_3d = fig.axes
    assert ax_3d.name == "3d" and ax_r.get_yscale() == "log"
    assert len(ax_q.get_lines()) == 6
    spans = [p for p in ax_q.patches]
    kinds = {p.kind for p in res.problems}
    assert len(spans) == len(res.problems) and "unreachable" in kinds
    colours = {tuple(np.round(p.get_facecolor()[:3], 3)) for p in spans}
    from matplotlib.colors import to_rgb

    assert tuple(np.round(to_rgb(PROBLEM_COLOURS["unreachable"]), 3)) in colours
    flat = cartesian(res, tool_path=False)
    assert len(flat.axes) == 2


def test_demo_section_finds_the_three_problems(tmp_path: Path) -> None:
    from sixr.cli.demo import cartesian_problems

    assert cartesian_problems(sixr.Robot.seed(), str(tmp_path))
    names = sorted(p.name for p in tmp_path.glob("cartesian_*.png"))
    assert names == ["cartesian_branch.png", "cartesian_singular.png", "cartesian_unreachable.png"]
