"""IK of a pose file with a robot from a URDF: every solution, streamed to disk.

    python examples/ik_urdf_poses.py ARM.urdf POSES.npy OUT_DIR [--tip-link tool0]
    python examples/ik_urdf_poses.py --demo OUT_DIR      # UR5 of example-robot-data, --n poses

POSES is a .npy file of shape (N, 4, 4) (or (N, 16)), or a .csv file with 16
row-major values per row, in the URDF's base_link frame, metres. OUT_DIR receives
q.npy (N, K, 6), valid.npy, count.npy, residual.npy and status.npy; memory stays
bounded whatever N is (sixr.stream). Then the script checks a sample of the
solutions by FK and prints how many poses were reachable.
"""

from __future__ import annotations

import argparse
import importlib.metadata
from pathlib import Path

import numpy as np

import sixr


def demo_inputs(folder: Path, n: int) -> tuple[Path, Path]:
    """The UR5 URDF shipped by example-robot-data, and n random reachable poses."""
    dist = importlib.metadata.distribution("example-robot-data")
    urdf = next(f for f in dist.files or () if str(f).endswith("/ur5_robot.urdf"))
    path = Path(str(dist.locate_file(urdf)))
    robot = sixr.Robot.from_urdf(path, tip_link="tool0")
    q = np.random.default_rng(0).uniform(robot.lower / 2, robot.upper / 2, (n, 6))
    folder.mkdir(parents=True, exist_ok=True)
    np.save(folder / "poses.npy", robot.fk(q))
    return path, folder / "poses.npy"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", help="URDF POSES OUT_DIR, or OUT_DIR with --demo")
    ap.add_argument("--demo", action="store_true", help="use the UR5 of example-robot-data")
    ap.add_argument("--base-link", help="default: the URDF's root link")
    ap.add_argument("--tip-link", help="default: the child of the sixth revolute joint")
    ap.add_argument("--chunk", type=int, default=sixr.stream.CHUNK)
    ap.add_argument("--n", type=int, default=100_000, help="--demo: number of poses")
    args = ap.parse_args()
    if args.demo:
        out = Path(args.paths[0])
        urdf, poses = demo_inputs(out, args.n)
        tip = args.tip_link or "tool0"
    else:
        urdf, poses, out = (Path(p) for p in args.paths)
        tip = args.tip_link

    robot = sixr.Robot.from_urdf(urdf, base_link=args.base_link, tip_link=tip)
    print(f"{robot.name}: IK solver {robot.solver}, {sixr.stream.slots(robot)} slots")
    summary = sixr.stream.ik(robot, poses, out, chunk=args.chunk, progress=True)
    print(
        f"{summary.n:,} poses in {summary.seconds:.2f} s ({summary.n / summary.seconds:,.0f}/s): "
        f"{summary.solutions:,} solutions; statuses {summary.status_counts}; "
        f"working memory ≤ {summary.peak_bytes / 1e6:.0f} MB"
    )
    # Check a sample by FK: every valid slot reaches its pose.
    q = np.load(out / "q.npy", mmap_mode="r")
    valid = np.load(out / "valid.npy", mmap_mode="r")
    rows = np.random.default_rng(1).choice(summary.n, min(summary.n, 1000), replace=False)
    T = sixr.stream.open_source(poses, (4, 4), "poses")
    worst = 0.0
    for i in np.sort(rows):
        target = T.read(int(i), int(i) + 1)[0]
        for k in np.flatnonzero(valid[i]):
            worst = max(worst, float(np.abs(robot.fk(q[i, k]) - target).max()))
    print(f"FK check of {rows.size} poses: max |FK(q) - T| = {worst:.1e}")
    assert worst < 1e-9 * robot.scale


if __name__ == "__main__":
    main()
