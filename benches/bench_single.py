"""Single-call benchmark: one pose per `robot.ik(T)` call, one joint vector per
`robot.fk(q)` call, in a Python loop, beside the other IK libraries' single calls.

    python benches/bench_single.py                  # this build and the peers
    python benches/bench_single.py --against PYTHON # alternated with another build
    python benches/bench_single.py --quick          # smoke run (CI)

Method: for each built-in robot, N poses made by FK of random joint vectors within
the limits; each library solves them one call per pose in a plain `for` loop (sixr:
`robot.ik(T[i])` with `T[i]` a float64 (4, 4) view; FK: `robot.fk(q[i])`). A round
times every loop `--repeat` times and keeps the best mean per call (the least
disturbed by other processes). With `--against PYTHON` (an interpreter whose `sixr`
is another build, e.g. the last landing) each round also runs in that interpreter
in a subprocess, alternately, so both builds see the same host conditions; the
table gives each build's median over the rounds and their ratio. Peers: EAIK,
py-opw-kinematics, ik-geo (benches/_external.py), when installed and able to model
the arm; they run in this interpreter, each timed on its own IK call with the pose
already in its input form (`solve.raw` of benches/_external.py: the conversion
from a (4, 4) array, done before the loop, is not counted).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import sixr

sys.path.insert(0, str(Path(__file__).parent))
from _external import ADAPTERS

ROBOTS = ("seed", "puma560", "irb2400", "ur5")


def _best(loop: Callable[[], None], n: int, repeat: int) -> float:
    """Best mean time per call (seconds) of `loop` (n calls) over `repeat` runs."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        loop()
        best = min(best, (time.perf_counter() - t0) / n)
    return float(best)


def _inputs(robot: sixr.Robot, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(5)
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    q = rng.uniform(lo, hi, (n, 6))
    return q, robot.fk(q)


def sixr_round(n: int, repeat: int) -> dict[str, float]:
    """This interpreter's sixr: seconds per call, keyed "ik/ROBOT" and "fk/ROBOT"."""
    out = {}
    for name in ROBOTS:
        robot = sixr.Robot.builtin(name)
        q, T = _inputs(robot, n)
        Ts, qs = list(T), list(q)
        robot.ik(Ts[0])  # the IK model is built on the first call

        def ik_loop(robot: sixr.Robot = robot, Ts: list[np.ndarray] = Ts) -> None:
            for t in Ts:
                robot.ik(t)

        def fk_loop(robot: sixr.Robot = robot, qs: list[np.ndarray] = qs) -> None:
            for x in qs:
                robot.fk(x)

        out[f"ik/{name}"] = _best(ik_loop, n, repeat)
        out[f"fk/{name}"] = _best(fk_loop, n, repeat)
    return out


def peers_round(n: int, repeat: int) -> dict[str, float]:
    """The other libraries' single IK calls: seconds per call, keyed "LIB/ROBOT"."""
    out = {}
    for name in ROBOTS:
        robot = sixr.Robot.builtin(name)
        _, T = _inputs(robot, n)
        Ts = list(T)
        for lib, make in ADAPTERS.items():
            solve = make(robot)
            if solve is None:
                continue
            prepare, call = solve.raw  # type: ignore[attr-defined]
            args = [prepare(t) for t in Ts]

            def loop(call: Callable[[object], object] = call, args: list = args) -> None:
                for a in args:
                    call(a)

            out[f"{lib}/{name}"] = _best(loop, n, repeat)
    return out


def _us(x: float | None) -> str:
    return "n/a" if x is None else f"{x * 1e6:.2f} µs"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes (smoke run)")
    ap.add_argument("--against", metavar="PYTHON", help="interpreter of the build to compare")
    ap.add_argument("--rounds", type=int, default=None, help="alternated rounds (default 5)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    n, repeat = (50, 2) if args.quick else (500, 7)
    rounds = args.rounds or (1 if args.quick else 5)
    if args.worker:
        print(json.dumps(sixr_round(n, repeat)))
        return
    from sixr._bench import format_table, machine

    print(f"machine: {machine()}\n")
    ours: list[dict[str, float]] = []
    theirs: list[dict[str, float]] = []
    peers: list[dict[str, float]] = []
    cmd = [args.against or "", __file__, "--worker"] + (["--quick"] if args.quick else [])
    for _ in range(rounds):
        ours.append(sixr_round(n, repeat))
        if args.against:
            done = subprocess.run(cmd, capture_output=True, text=True, check=True)
            theirs.append(json.loads(done.stdout))
        peers.append(peers_round(n, repeat))

    def med(runs: list[dict[str, float]], key: str) -> float | None:
        vals = [r[key] for r in runs if key in r]
        return statistics.median(vals) if vals else None

    rows = []
    for name in ROBOTS:
        for what in ("ik", "fk"):
            key = f"{what}/{name}"
            a, b = med(ours, key), med(theirs, key)
            row = [name, f"robot.{what}({'T' if what == 'ik' else 'q'})", _us(a)]
            if args.against:
                row += [_us(b), "" if a is None or b is None else f"{b / a:.2f}×"]
            rows.append(row)
        for lib in ADAPTERS:
            p, a = med(peers, f"{lib}/{name}"), med(ours, f"ik/{name}")
            if p is None:
                continue
            row = [name, f"{lib} IK", _us(p)]
            if args.against:
                row += ["", ""]
            rows.append([*row, f"sixr {p / a:.2f}× faster" if a else ""])
    headers = ["robot", "call", "this build"]
    if args.against:
        headers += ["other build", "other / this"]
        print(f"other build: {args.against}")
    for r in rows:
        r += [""] * (len(headers) + 1 - len(r))
    print(
        f"One call per pose / joint vector, {n} per robot, best of {repeat} per round, "
        f"median of {rounds} round(s)\n" + format_table([*headers, "vs sixr IK"], rows)
    )


if __name__ == "__main__":
    main()
