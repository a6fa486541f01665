"""The ``sixr`` command line: help, demo, fk on .npy/.csv files, bench."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sixr
from sixr.cli import main


def test_help_lists_the_subcommands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    for cmd in ("demo", "fk", "bench"):
        assert cmd in out


def test_console_script_runs() -> None:
    r = subprocess.run(
        [sys.executable, "-m", "sixr.cli", "--version"], capture_output=True, text=True, check=True
    )
    assert sixr.__version__ in r.stdout


def test_demo_reproduces_paper_and_reports_both_pose_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # the demo writes its trajectory figure to --outdir (.)
    assert main(["demo", "--n", "2000"]) == 0
    out = capsys.readouterr().out
    assert "-404.2436" in out and "699.6833" in out  # the paper's matrix, reproduced
    assert "16.3524" in out  # the paper's (wrong) theta4, shown beside ours
    rows = {s.split()[0]: s.split() for s in out.splitlines() if s.endswith(" deg")}
    assert float(rows["paper"][-4]) > 30  # the paper's answer is tens of mm off
    assert float(rows["sixr"][-4]) < 1e-9


@pytest.mark.parametrize("suffix", [".npy", ".csv"])
def test_fk_files(tmp_path: Path, suffix: str) -> None:
    q = np.random.default_rng(0).uniform(-1, 1, (5, 6))
    src = tmp_path / f"q{suffix}"
    out = tmp_path / f"T{suffix}"
    if suffix == ".npy":
        np.save(src, q)
    else:
        np.savetxt(src, q, delimiter=",")
    assert main(["fk", str(src), "-o", str(out), "--robot", "puma560"]) == 0
    T = np.load(out) if suffix == ".npy" else np.loadtxt(out, delimiter=",").reshape(-1, 4, 4)
    np.testing.assert_allclose(T, sixr.Robot.puma560().fk(q), atol=1e-15)


def test_fk_degrees_and_bad_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "q.csv"
    src.write_text("0,0,30,30,30,0\n")
    assert main(["fk", str(src), "--degrees"]) == 0
    assert "-404.24" in capsys.readouterr().out
    bad = tmp_path / "q.txt.gz"
    bad.write_text("x")
    assert main(["fk", str(bad)]) == 2
    assert "expected a .npy or .csv" in capsys.readouterr().err


def test_bench_quick(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--quick"]) == 0
    out = capsys.readouterr().out
    assert "ratio" in out and "machine:" in out


def test_ik_file_all_solutions_and_nearest(tmp_path: Path) -> None:
    robot = sixr.Robot.seed()
    q = np.radians([[0, 0, 30, 30, 30, 0], [10, 20, -30, 40, 50, 60]])
    T = robot.fk(q)
    src = tmp_path / "T.csv"
    np.savetxt(src, T.reshape(2, 16), delimiter=",")
    assert main(["ik", str(src), "-o", str(tmp_path / "sol.npz")]) == 0
    data = np.load(tmp_path / "sol.npz")
    assert data["q"].shape == (2, 8, 6) and (data["count"] == 8).all()
    near = tmp_path / "near.npy"
    assert main(["ik", str(src), "-o", str(near), "--nearest", "0,0,30,30,30,0", "--degrees"]) == 0
    np.testing.assert_allclose(np.load(near)[0], np.degrees(q[0]), atol=1e-9)
    with pytest.raises(SystemExit):
        main(["ik", str(src)])  # -o is required
    assert main(["ik", str(src), "-o", str(tmp_path / "x.npy")]) == 2


# ------------------------------------------------- --robot, streaming, the cluster
def _urdf_file(tmp_path: Path) -> Path:
    """The UR5 of example-robot-data (in the test extra)."""
    import importlib.metadata

    dist = importlib.metadata.distribution("example-robot-data")
    hit = next(f for f in dist.files or () if str(f).endswith("/ur5_robot.urdf"))
    return Path(str(dist.locate_file(hit)))


def test_every_robot_command_takes_a_robot_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    urdf = _urdf_file(tmp_path)
    assert (
        main(
            ["robot", "--robot", str(urdf), "--tip-link", "tool0", "-o", str(tmp_path / "ur5.toml")]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "solver parallel" in out and "0.089159" in out and "lengths in m" in out
    from_urdf = sixr.Robot.from_urdf(urdf, tip_link="tool0")
    q = np.random.default_rng(0).uniform(-3, 3, (7, 6))
    np.save(tmp_path / "q.npy", q)
    for robot in (str(tmp_path / "ur5.toml"), str(urdf)):
        extra = ["--tip-link", "tool0"] if robot.endswith(".urdf") else []
        assert (
            main(
                [
                    "fk",
                    str(tmp_path / "q.npy"),
                    "-o",
                    str(tmp_path / "T.npy"),
                    "--robot",
                    robot,
                    *extra,
                ]
            )
            == 0
        )
        assert np.array_equal(np.load(tmp_path / "T.npy"), from_urdf.fk(q))
    sixr.Robot.seed().save(tmp_path / "seed.json")
    assert (
        main(
            [
                "traj",
                "--q0",
                "0",
                "0",
                "0",
                "0",
                "0",
                "0",
                "--qf",
                "10",
                "10",
                "10",
                "10",
                "10",
                "200",
                "--duration",
                "1",
                "--degrees",
                "--robot",
                str(tmp_path / "seed.json"),
            ]
        )
        == 2
    )
    assert "--qf: joint 6 = 200.0 is outside the limits of 'seed'" in capsys.readouterr().err
    assert (
        main(
            [
                "traj",
                "--q0",
                *["0"] * 6,
                "--qf",
                *["1"] * 6,
                "--duration",
                "1",
                "--robot",
                str(tmp_path / "ur5.toml"),
            ]
        )
        == 0
    )
    assert "re-timed to the limits" in capsys.readouterr().out  # the UR5's 3.15 rad/s
    assert main(["fk", str(tmp_path / "q.npy"), "--robot", "ur6"]) == 2
    assert (
        "expected a built-in model (seed, puma560, ur5, irb2400) or a file"
        in capsys.readouterr().err
    )
    assert main(["fk", str(tmp_path / "q.npy"), "--robot", str(urdf), "--tip-link", "nope"]) == 2
    assert "tip_link='nope' is not a link of the file" in capsys.readouterr().err


@pytest.mark.parametrize("output", ["sol.npz", "sol_dir", "sol.zarr"])
def test_ik_streams_any_output(
    tmp_path: Path, output: str, capsys: pytest.CaptureFixture[str]
) -> None:
    import zarr

    robot = sixr.Robot.ur5()
    T = robot.fk(np.random.default_rng(1).uniform(-3, 3, (1000, 6)))
    np.save(tmp_path / "T.npy", T.reshape(1000, 16))
    full = robot.ik(T)
    out = tmp_path / output
    args = ["ik", str(tmp_path / "T.npy"), "-o", str(out), "--robot", "ur5", "--chunk", "77"]
    assert main([*args, "--degrees", "--progress"]) == 0
    assert (
        f"1000 poses, solver parallel: {int(full.count.sum())} solutions" in capsys.readouterr().out
    )
    if output.endswith(".npz"):
        data = dict(np.load(out))
    elif output.endswith(".zarr"):
        g = zarr.open_group(str(out), mode="r")
        data = {f: g[f][:] for f in g.array_keys()}
    else:
        data = {p.stem: np.load(p) for p in out.iterdir()}
    assert sorted(data) == sorted(
        ("q", "valid", "count", "residual", "status", "singular", "within_limits")
    )
    assert np.array_equal(data["q"], np.degrees(full.q), equal_nan=True)
    for f in ("valid", "count", "residual", "status", "singular", "within_limits"):
        assert np.array_equal(data[f], getattr(full, f), equal_nan=True), f


def test_ik_nearest_streams_to_csv_in_degrees(tmp_path: Path) -> None:
    robot = sixr.Robot.seed()
    q = np.random.default_rng(2).uniform(-1, 1, (500, 6))
    np.savetxt(tmp_path / "T.csv", robot.fk(q).reshape(500, 16), delimiter=",")
    T = np.loadtxt(tmp_path / "T.csv", delimiter=",").reshape(500, 4, 4)
    args = [
        "ik",
        str(tmp_path / "T.csv"),
        "--nearest",
        "0,0,30,30,30,0",
        "--degrees",
        "--chunk",
        "64",
    ]
    assert main([*args, "-o", str(tmp_path / "near.csv")]) == 0
    expect = robot.ik_nearest(T, np.radians([0, 0, 30, 30, 30, 0]))
    back = np.loadtxt(tmp_path / "near.csv", delimiter=",")
    np.testing.assert_array_equal(back, np.degrees(expect))


def test_ik_on_a_cluster(
    dask_cluster: object, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = sixr.Robot.irb2400()
    T = robot.fk(np.random.default_rng(3).uniform(-2, 2, (2000, 6)))
    np.save(tmp_path / "T.npy", T)
    address = dask_cluster.scheduler_address  # type: ignore[attr-defined]
    base = [
        "ik",
        str(tmp_path / "T.npy"),
        "--robot",
        "irb2400",
        "--scheduler",
        address,
        "--chunk",
        "300",
    ]
    assert main([*base, "-o", str(tmp_path / "sol.npz"), "--fields", "q,count,status"]) == 0
    full = robot.ik(T)
    assert (
        f"2000 poses, solver spherical: {int(full.count.sum())} solutions"
        in capsys.readouterr().out
    )
    with np.load(tmp_path / "sol.npz") as data:
        assert sorted(data.files) == ["count", "q", "status"]
        for f in data.files:
            assert np.array_equal(data[f], getattr(full, f), equal_nan=True)
    assert main([*base, "-o", str(tmp_path / "near.npy"), "--nearest", "0,0,0,0,0,0"]) == 0
    assert np.array_equal(
        np.load(tmp_path / "near.npy"), robot.ik_nearest(T, np.zeros(6)), equal_nan=True
    )
    assert (
        main([*base, "-o", str(tmp_path / "x.npz"), "--nearest", "0,0,0,0,0,0", "--sequential"])
        == 2
    )
    assert main([*base[:1], str(tmp_path / "T.csv"), *base[2:], "-o", str(tmp_path / "y.npz")]) == 2
    assert "--scheduler reads .npy input" in capsys.readouterr().err
