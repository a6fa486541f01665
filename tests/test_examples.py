"""The scripts in examples/ run (with small sizes) and check their own results."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

import sixr

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run(script: str, *args: str) -> str:
    r = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def test_every_example_is_tested() -> None:
    tested = {"ik_urdf_poses.py", "dask_run.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_ik_of_a_pose_file_with_a_urdf_robot(tmp_path: Path) -> None:
    out = run(
        "ik_urdf_poses.py", "--demo", str(tmp_path / "demo"), "--n", "20000", "--chunk", "3000"
    )
    assert "ur5: IK solver parallel, 8 slots" in out and "20,000 poses" in out
    assert "FK check of 1000 poses" in out
    assert np.load(tmp_path / "demo" / "q.npy", mmap_mode="r").shape == (20_000, 8, 6)
    # a URDF and a .csv pose file of one's own (here the UR3's, copied)
    import importlib.metadata

    dist = importlib.metadata.distribution("example-robot-data")
    src = next(f for f in dist.files or () if str(f).endswith("/ur3_robot.urdf"))
    urdf = tmp_path / "ur3.urdf"
    urdf.write_text(Path(str(dist.locate_file(src))).read_text())
    robot = sixr.Robot.from_urdf(urdf, tip_link="tool0")
    T = robot.fk(np.random.default_rng(2).uniform(-3, 3, (500, 6)))
    np.savetxt(tmp_path / "poses.csv", T.reshape(500, 16), delimiter=",", fmt="%.17g")
    out = run(
        "ik_urdf_poses.py",
        str(urdf),
        str(tmp_path / "poses.csv"),
        str(tmp_path / "ur3"),
        "--tip-link",
        "tool0",
    )
    assert "500 poses" in out and "FK check of 500 poses" in out
    expect = robot.ik(np.loadtxt(tmp_path / "poses.csv", delimiter=",").reshape(500, 4, 4))
    assert np.array_equal(np.load(tmp_path / "ur3" / "q.npy"), expect.q, equal_nan=True)


def test_dask_run_on_a_local_cluster(tmp_path: Path) -> None:
    out = run("dask_run.py", str(tmp_path), "--n", "20000", "--chunk", "5000")
    assert "20,000 poses" in out and "bit for bit" in out
    assert np.load(tmp_path / "solutions" / "count.npy").shape == (20_000,)
