"""Following Cartesian paths: the global branch choice and the diagnosis.

Expected values come from independent sources: FK of the solution, the segment and
slerp by hand, the seed robot's reach boundary derived from its DH table by hand, the
numpy reference IK and its finite differences, the exhaustive numpy DP.
"""

from __future__ import annotations

import numpy as np
import pytest

import sixr
from sixr import _core
from sixr.cartesian import (
    BranchProblem,
    CartesianPath,
    NearSingular,
    PathStatus,
    Unreachable,
    joint_rates,
)
from sixr.cartesian.geometry import rotation_angle, rotation_exp
from sixr.reference import cartesian as ref
from sixr.reference import ik as ref_ik
from sixr.reference import ik_parallel as ref_ik_parallel
from sixr.testing import random_general_arm


def _line(robot: sixr.Robot, q0: np.ndarray, dp: np.ndarray, rot_deg: np.ndarray) -> np.ndarray:
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += dp * robot.scale
    T1[:3, :3] = T0[:3, :3] @ rotation_exp(np.radians(rot_deg))
    return np.stack([T0, T1])


INSIDE = {
    "seed": (lambda: sixr.Robot.seed(), [10, 20, 40, 30, 50, 20], "auto"),
    "puma560": (lambda: sixr.Robot.puma560(), [10, 45, -160, 20, 45, 10], "auto"),
    "ur5": (lambda: sixr.Robot.ur5(), [10, -60, 80, -40, 50, 20], "auto"),
    "general": (
        lambda: random_general_arm(np.random.default_rng(1), offsets=True, base_tool=True),
        [10, 20, 40, 30, 50, 20],
        "general",
    ),
}


@pytest.mark.parametrize("name", list(INSIDE))
def test_line_inside_the_workspace_is_followed_exactly_on_one_branch(name: str) -> None:
    make, q_deg, solver = INSIDE[name]
    robot = make()
    q0 = np.radians(q_deg)
    T = _line(robot, q0, np.array([0.03, -0.02, 0.04]), np.array([5.0, -8.0, 6.0]))
    res = robot.cartesian_path(T, q_start=q0, solver=solver)  # type: ignore[arg-type]
    assert res.ok, res.summary()
    assert np.allclose(res.q[0], q0, atol=1e-9)
    L = robot.scale
    F = robot.fk(res.q)
    # Position on the segment, by hand: p0 + u (p1 − p0) with u = s (one segment).
    p0, p1 = T[0, :3, 3], T[1, :3, 3]
    assert np.abs(F[:, :3, 3] - (p0 + res.s[:, None] * (p1 - p0))).max() < 1e-9 * L
    # Orientation: the quaternion slerp at u = s.
    q_a, q_b = ref.quat_from_matrix(T[0, :3, :3]), ref.quat_from_matrix(T[1, :3, :3])
    R = ref.quat_to_matrix(ref.quat_slerp(q_a[None], q_b[None], res.s))
    assert rotation_angle(F[:, :3, :3], R).max() < 1e-9
    # One branch throughout, joint steps bounded.
    assert res.breaks == 0 and np.all(res.gap == 0)
    if solver != "general":
        assert np.unique(res.slot).size == 1
    assert np.all(res.status == PathStatus.OK)
    steps = np.abs(np.diff(res.q, axis=0)).max(-1)
    gap_len = res.path.length * np.diff(res.s)
    assert np.all(steps <= 0.3 * np.sqrt(gap_len / (0.01 * L)) + 1e-12)
    assert steps.max() < 0.05


def test_reach_boundary_of_the_seed_robot_from_its_geometry() -> None:
    # By hand from Table I (modified DH, a = 0, d = (366.5, 242, 0, 356, 0, 280)):
    # axes 1 and 2 meet at O = (0, 0, 366.5); joint 3's axis crosses joint 2's axis
    # 242 along it, so that point P runs on the horizontal circle of radius 242 about
    # O; the wrist centre W is 356 from P (along z4) and the flange 280 from W along
    # the tool's z axis. W is reachable iff some P on the circle is 356 from it, and
    # the outer boundary is the torus (ρ − 242)² + (z − 366.5)² = 356², ρ the distance
    # of W from the base axis (the inner one is (ρ + 242)² + (z − 366.5)² = 356²).
    robot = sixr.Robot.seed()
    R = np.diag([1.0, -1.0, -1.0])  # tool z pointing down: W = p + (0, 0, 280)
    h = 100.0  # W's height above O
    x0, x1 = 300.0, 700.0
    T = np.stack([np.eye(4), np.eye(4)])
    for T_, x in zip(T, (x0, x1), strict=True):
        T_[:3, :3] = R
        T_[:3, 3] = (x, 0.0, 366.5 + h - 280.0)
    rho_b = 242.0 + np.sqrt(356.0**2 - h**2)
    s_b = (rho_b - x0) / (x1 - x0)
    res = robot.cartesian_path(T)
    out = res.problems_of(Unreachable)
    assert len(out) == 1, res.summary()
    rec = out[0]
    step = 0.01 * robot.scale / res.path.length  # one initial sampling step, in s
    assert abs(rec.s[0] - s_b) <= step and rec.s[1] == 1.0
    assert rec.s[0] >= s_b  # the first unreachable sample is outside the torus
    # The deviation grows with the distance beyond the boundary: at the far end the
    # wrist centre is 700 − 583.7 mm out radially; the nearest reachable pose is at
    # least that much minus the slack of the tool orientation, at most that plus L·θ.
    assert 0 < rec.deviations[0] < rec.deviation
    assert rec.deviation_s == 1.0
    assert np.all(res.status[rec.samples[0] : rec.samples[1] + 1] == PathStatus.UNREACHABLE)
    assert np.all(np.isnan(res.q[rec.samples[0] :]))


def _wrist_line(offset: float, azimuth_deg: float) -> tuple[sixr.Robot, np.ndarray, np.ndarray]:
    """A vertical 80 mm line through (offset 0) or beside the seed robot's wrist
    singularity at q = (0.3, 0.2, 0.5, 0.4, 0, 0.1), constant orientation."""
    robot = sixr.Robot.seed()
    q0 = np.array([0.3, 0.2, 0.5, 0.4, 0.0, 0.1])
    T0 = robot.fk(q0)
    a = np.radians(azimuth_deg)
    n = np.array([np.cos(a), np.sin(a), 0.0])
    T = np.stack([T0.copy(), T0.copy()])
    T[0, :3, 3] += -40.0 * np.array([0, 0, 1.0]) + offset * n
    T[1, :3, 3] += 40.0 * np.array([0, 0, 1.0]) + offset * n
    q_start = robot.ik(T[0]).q[4]  # the branch of q0 (slot 4: θ5 ≥ 0)
    return robot, T, q_start


def _nearest_neighbour(q: np.ndarray, valid: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """Sample by sample the valid solution nearest (modulo 2π) to the previous one,
    unwrapped: the plain continuation a fine grid allows."""
    out = np.empty((q.shape[0], 6))
    prev = q0
    for k in range(q.shape[0]):
        c = q[k][valid[k]]
        c = c + 2 * np.pi * np.round((prev - c) / (2 * np.pi))
        prev = out[k] = c[np.argmin(np.abs(c - prev).max(-1))]
    return out


def test_line_through_the_wrist_singularity() -> None:
    robot, T, q_start = _wrist_line(0.0, 0.0)
    res = robot.cartesian_path(T, q_start=q_start)
    sing = res.problems_of(NearSingular)
    assert sing and not res.problems_of(BranchProblem), res.summary()
    rec = sing[0]
    assert isinstance(rec, NearSingular)
    assert rec.joints == (3, 5)  # joints 4 and 6 align
    assert rec.crossing and rec.sigma_min < 1e-6
    # No flipped branch: θ5 passes through zero once, θ4 and θ6 stay smooth.
    assert res.breaks == 0 and np.all(np.isfinite(res.q))
    t5 = res.q[:, 4]
    assert np.count_nonzero(np.diff(np.sign(t5[np.abs(t5) > 1e-12])) != 0) == 1
    assert np.abs(np.diff(res.q[:, [3, 5]], axis=0)).max() < 0.05
    assert abs(rec.s[0] - 0.5) < 1e-3  # the singular pose is the middle of the line


def test_line_one_mm_beside_the_wrist_singularity_peak_rate_matches_reference() -> None:
    robot, T, q_start = _wrist_line(1.0, 180.0)
    res = robot.cartesian_path(T, q_start=q_start)
    sing = res.problems_of(NearSingular)
    assert len(sing) == 1 and res.breaks == 0, res.summary()
    rec = sing[0]
    assert isinstance(rec, NearSingular)
    assert rec.joint in (3, 5) and set(rec.joints) >= {3, 5} and not rec.crossing
    assert np.all(res.q[:, 4] > 0)  # the wrist does not flip: θ5 keeps its sign
    # Independent estimate: the numpy reference IK on a fine uniform grid, followed
    # by nearest neighbour (safe at this spacing), differentiated numerically.
    s = np.linspace(0.0, 1.0, 8001)  # 0.01 mm steps
    poses = np.repeat(T[:1], s.size, axis=0)
    poses[:, :3, 3] = T[0, :3, 3] + s[:, None] * (T[1, :3, 3] - T[0, :3, 3])
    sol = ref_ik(robot, poses)
    q_ref = _nearest_neighbour(sol.q, sol.valid, q_start)
    assert np.abs(np.diff(q_ref, axis=0)).max() < 0.2
    peak_ref = np.abs(np.gradient(q_ref[:, rec.joint], s)).max()
    assert rec.peak_rate == pytest.approx(peak_ref, rel=1e-2)
    # The rate per length unit, and the tool speed that keeps it at a limit.
    assert rec.rate_per_length == pytest.approx(rec.peak_rate / 80.0)


def test_speed_and_limits_give_joint_speeds_in_the_record() -> None:
    base, T, q_start = _wrist_line(1.0, 180.0)
    robot = sixr.Robot.from_dh(**{**base.spec(), "vmax": np.full(6, 2.0), "amax": np.full(6, 10.0)})
    res = robot.cartesian_path(T, q_start=q_start, speed=50.0)
    (rec,) = res.problems_of(NearSingular)
    assert isinstance(rec, NearSingular)
    assert rec.joint_speed == pytest.approx(rec.peak_rate * 50.0 / 80.0)
    assert rec.vmax == 2.0
    assert rec.max_tool_speed == pytest.approx(2.0 * 80.0 / rec.peak_rate)
    assert rec.joint_speed > rec.vmax  # 50 mm/s is too fast there


def _branch_case(lower4: float, upper4: float) -> tuple[sixr.Robot, np.ndarray, np.ndarray]:
    """The seed robot with joint 4 limited to [lower4, upper4] (degrees): on the line
    150 mm down from q0, the start branch's θ4 rises 80° → 108.5°, its wrist flip
    rises −100° → −71.5° and the other elbow's θ4 falls 92.8° → 65.6°."""
    seed = sixr.Robot.seed()
    lo, hi = seed.lower.copy(), seed.upper.copy()
    lo[3], hi[3] = np.radians(lower4), np.radians(upper4)
    robot = sixr.Robot.from_dh(**{**seed.spec(), "lower": lo, "upper": hi})
    q0 = np.radians([10, 20, 40, 80, 50, 0])
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.0, -150.0]
    return robot, np.stack([T0, T1]), q0


def _reference_breaks(robot: sixr.Robot, res: sixr.cartesian.CartesianResult) -> int:
    """Fewest breaks of any branch sequence over the result's samples, by the numpy
    reference IK and the exhaustive numpy DP (free start)."""
    sol = ref_ik(robot, res.poses)
    gap = res.path.length * np.diff(res.s)
    bound = np.repeat(np.minimum(3.0, 0.3 * np.sqrt(gap / (0.01 * robot.scale)))[:, None], 6, 1)
    _, _, breaks, _ = ref.follow(sol.q, sol.valid, bound, robot.lower, robot.upper)
    return breaks


def test_branch_problem_no_branch_follows_the_line_split_remedy() -> None:
    robot, T, q0 = _branch_case(-85.0, 90.0)
    res = robot.cartesian_path(T, q_start=q0)
    branch = res.problems_of(BranchProblem)
    assert len(branch) == 1 and res.breaks == 1, res.summary()
    assert _reference_breaks(robot, res) >= 1  # indeed no branch follows the line
    rec = branch[0]
    assert isinstance(rec, BranchProblem)
    assert rec.cause == "joint limit" and rec.limit_joint == 3
    assert rec.remedy is not None and rec.remedy.action == "split"
    move = rec.remedy.move
    end = move.sample(move.duration).q
    assert np.allclose(end, rec.remedy.q_to) and np.allclose(move.sample(0.0).q, rec.remedy.q_from)
    # The move ends on the goal's branch: its slot is the path's final slot, and it
    # reaches the pose at the split point.
    k = int(np.searchsorted(res.s, rec.remedy.s))
    assert rec.remedy.slot == res.slot[-1] == res.slot[rec.samples[1]]
    assert np.abs(robot.fk(rec.remedy.q_to) - res.poses[k]).max() < 1e-9 * robot.scale
    assert np.abs(robot.fk(rec.remedy.q_from) - res.poses[k]).max() < 1e-9 * robot.scale
    # Everything after the switch stays on that branch.
    assert np.all(res.slot[rec.samples[1] :] == res.slot[-1])
    assert res.status[rec.samples[1]] == PathStatus.BRANCH_SWITCH
    with pytest.raises(ValueError, match="branch switch"):
        res.retime(vmax=np.ones(6), amax=np.ones(6))


def test_branch_problem_with_a_working_branch_suggests_a_move_at_the_start() -> None:
    robot, T, q0 = _branch_case(-85.0, 100.0)
    res = robot.cartesian_path(T, q_start=q0)
    (rec,) = res.problems_of(BranchProblem)
    assert isinstance(rec, BranchProblem) and rec.remedy is not None
    assert rec.remedy.action == "move at start" and rec.remedy.s == 0.0
    assert np.allclose(rec.remedy.q_from, q0)
    assert np.abs(robot.fk(rec.remedy.q_to) - T[0]).max() < 1e-9 * robot.scale
    # Following the path from the suggested configuration works, on its branch
    # throughout: the move ends on the goal's branch.
    again = robot.cartesian_path(T, q_start=rec.remedy.q_to)
    assert again.ok, again.summary()
    assert np.all(again.slot == rec.remedy.slot)
    sol = robot.ik(T[1])
    assert sol.within_limits[again.slot[-1]]


def test_dp_matches_the_exhaustive_reference_on_random_layers() -> None:
    rng = np.random.default_rng(7)
    for trial in range(150):
        m, k = int(rng.integers(2, 10)), int(rng.integers(1, 5))
        base = rng.uniform(-np.pi, np.pi, (k, 6))
        q = np.angle(np.exp(1j * (base[None] + np.cumsum(rng.normal(0, 0.15, (m, k, 6)), 0))))
        valid = rng.random((m, k)) > 0.15
        q[~valid] = np.nan
        bound = np.full((m - 1, 6), 0.35)
        kind = trial % 3
        lo = np.full(6, -np.inf) if kind == 0 else np.full(6, -np.pi if kind == 1 else -2 * np.pi)
        hi = -lo
        if kind == 2:
            lo[:3], hi[:3] = -2.5, 2.5
        w = rng.uniform(0.5, 2, 6)
        fq, _fslot, _gap, _step, cost, breaks, _, _ = _core.cartesian_follow(
            np.ascontiguousarray(q), valid.astype(np.uint8), bound, list(lo), list(hi), list(w)
        )
        rq, _rslot, rbreaks, rcost = ref.follow(q, valid, bound, lo, hi, w)
        assert breaks == rbreaks, trial
        if breaks == 0:
            assert cost == pytest.approx(rcost, abs=1e-9), trial
            assert np.allclose(
                np.angle(np.exp(1j * (fq - rq))), 0, atol=1e-9
            ) or cost == pytest.approx(rcost)
        ok = np.isfinite(fq[:, 0])
        assert np.all((fq[ok] >= lo - 1e-12) & (fq[ok] <= hi + 1e-12))


def test_dp_never_costs_more_than_greedy_and_beats_it_on_a_constructed_case() -> None:
    rng = np.random.default_rng(8)
    robot = sixr.Robot.seed()
    compared = 0
    for _ in range(40):  # 20 random lines that stay in reach
        if compared == 20:
            break
        q0 = rng.uniform(robot.lower, robot.upper) * 0.5
        T = _line(robot, q0, rng.normal(0, 0.02, 3), rng.normal(0, 4, 3))
        res = robot.cartesian_path(T, q_start=q0)
        g = robot.ik_nearest(res.poses, q0, sequential=True)
        if not (np.all(np.isfinite(res.q)) and np.all(np.isfinite(g))):
            continue  # a line that leaves the reach: nothing to compare
        greedy_cost = float(np.linalg.norm(np.diff(g, axis=0), axis=-1).sum())
        assert res.cost <= greedy_cost + 1e-9
        compared += 1
    assert compared == 20
    # Constructed: three samples, two slots; the nearest first step (slot 0) leads
    # away (greedy total 0.264), the global choice takes slot 1 (0.13).
    q = np.zeros((3, 2, 6))
    q[1, 0, 0], q[1, 1, 1] = 0.10, 0.12
    q[2, 0, 0], q[2, 1, 1] = 0.38, 0.13
    valid = np.ones((3, 2), bool)
    inf = np.full(6, np.inf)
    out = _core.cartesian_follow(
        q, valid.astype(np.uint8), np.full((2, 6), 0.3), list(-inf), list(inf), [1.0] * 6, [0.0] * 6
    )
    _gq, gslot, gcost = ref.greedy(q, valid, np.zeros(6), -inf, inf)
    assert list(out[1]) == [0, 1, 1] and out[4] == pytest.approx(0.13)
    assert list(gslot) == [0, 0, 1] and gcost == pytest.approx(0.1 + np.hypot(0.1, 0.13))


def test_greedy_flips_the_wrist_beside_the_singularity_the_global_choice_does_not() -> None:
    # The seed geometry with the other elbow excluded (θ3 ≥ 0) and room for joints 4
    # and 6 to turn half a revolution (±2π), 1 mm beside the wrist singularity.
    base, T, q_start = _wrist_line(1.0, 0.0)
    lo, hi = base.lower.copy(), base.upper.copy()
    lo[2] = 0.0
    lo[[3, 5]], hi[[3, 5]] = -2 * np.pi, 2 * np.pi
    robot = sixr.Robot.from_dh(**{**base.spec(), "lower": lo, "upper": hi})
    path = CartesianPath(T, rotation_length=robot.scale)
    coarse = path.sample(np.linspace(0, 1, 9))  # 10 mm steps, as ctraj + ikine would use
    greedy = robot.select(robot.ik(coarse), q_start, sequential=True)
    assert greedy.slot[0] == 4 and 5 in greedy.slot  # the greedy choice flips the wrist
    res = robot.cartesian_path(T, q_start=q_start)
    assert res.breaks == 0 and np.all(res.slot == 4), res.summary()  # the global one does not
    assert np.all(res.q[:, 4] > 0)
    (rec,) = res.problems_of(NearSingular)
    assert isinstance(rec, NearSingular) and set(rec.joints) >= {3, 5}


_WRIST_HOME = {
    # q_start with θ5 = 0 (the wrist continuum: θ4 and θ6, or a UR's joints 2, 3, 4
    # and 6, are free while the pose is kept) and a 50 mm-scale line off it.
    "seed": ([0.1, -0.5, 0.6, 0.2, 0.0, -0.3], [0.05, 0.0, 0.0]),
    "puma560": ([0.3, -0.5, 0.4, 0.2, 0.0, 0.1], [0.0, 0.0, -0.05]),
    "ur5": ([0.3, -1.2, 1.4, -0.5, 0.0, 0.4], [0.05, 0.0, 0.0]),
}


@pytest.mark.parametrize("name", sorted(_WRIST_HOME))
def test_line_from_a_singular_start_configuration_reports_the_start_self_motion(
    name: str,
) -> None:
    """A line that starts at a wrist-singular q_start whose free joints are not where
    the line continues: the tool's first move fixes θ4 and θ6 (by its direction), so
    the joints must jump at s = 0. Reported as an unresolved near-singular stretch at
    the start, with the joint move onto the continuum member the line continues from;
    planning from that member follows the line with no jump. (It was refused:
    "no IK solution of the first sample within 0.001 rad of q_start".)"""
    robot = getattr(sixr.Robot, name)()
    qs_list, dp = _WRIST_HOME[name]
    qs = np.array(qs_list)
    T0 = robot.fk(qs)
    T1 = T0.copy()
    T1[:3, 3] += np.array(dp) * robot.scale
    res = robot.cartesian_path(np.stack([T0, T1]), q_start=qs)
    assert np.abs(res.q[0] - qs).max() < 1e-12  # the pinned start
    flips = [p for p in res.problems_of(NearSingular) if p.unresolved]
    assert len(flips) == 1, res.summary()
    (rec,) = flips
    assert isinstance(rec, NearSingular)
    assert rec.s[0] == 0.0 and rec.samples[0] == 0
    # No record of a single sample with no rate beside the flip.
    assert all(p.samples[1] > p.samples[0] for p in res.problems), res.summary()
    rm = rec.remedy
    assert rm is not None and rm.action == "reconfigure at start"
    assert np.array_equal(rm.q_from, qs)
    # Independent checks of q_to: FK reaches the first pose; it is another member of
    # the continuum (moved by more than the flip's floor, θ5 still 0); the move ends
    # there; the line from it is followed without a jump, where the reference IK of a
    # pose a step along the line has a solution next to it.
    assert np.abs(robot.fk(rm.q_to) - T0).max() < 1e-12 * robot.scale
    assert np.abs(rm.q_to - qs).max() > 0.05 and abs(rm.q_to[4]) < 1e-12
    assert np.allclose(rm.move.sample(rm.move.duration).q, rm.q_to, atol=1e-12)
    # Spherical wrist: θ4 + θ6 kept, the rest unchanged, the tool still along the
    # move (FK at 101 points); the UR's continuum (joints 2, 3, 4, 6) is curved.
    assert rm.self_motion == (name != "ur5")
    F = robot.fk(rm.move.sample(np.linspace(0, rm.move.duration, 101)).q)
    still = (np.abs(F[:, :3, :3] - T0[:3, :3]).max() < 1e-9) & (
        np.abs(F[:, :3, 3] - T0[:3, 3]).max() < 1e-9 * robot.scale
    )
    assert still == (name != "ur5")
    if name != "ur5":
        d = rm.q_to - qs
        assert np.abs(d[:3]).max() < 1e-12 and abs(d[3] + d[5]) < 1e-12
    res2 = robot.cartesian_path(np.stack([T0, T1]), q_start=rm.q_to)
    assert res2.breaks == 0 and not [p for p in res2.problems_of(NearSingular) if p.unresolved]
    assert np.abs(np.diff(res2.q, axis=0)).max() < 0.05
    Ts = T0.copy()
    Ts[:3, 3] += 1e-6 * (T1[:3, 3] - T0[:3, 3])
    near = (ref_ik_parallel if name == "ur5" else ref_ik)(robot, Ts[None])
    dist = np.abs(np.angle(np.exp(1j * (near.q[0] - rm.q_to)))).max(-1)
    assert np.nanmin(np.where(near.valid[0], dist, np.nan)) < 1e-3


@pytest.mark.parametrize(
    ("name", "dp", "self_motion"), [("seed", [0.02, 0, 0], True), ("ur5", [0, 0, 0.02], False)]
)
def test_line_from_a_stretched_elbow_reconfigures_at_the_start(
    name: str, dp: list[float], self_motion: bool
) -> None:
    """q_start with θ3 = 0. The seed robot's stretched elbow aligns axes 2 and 4 (a
    continuum: θ2 and θ4 turn by opposite amounts, the tool still); the UR5's is a
    fold where q_start's branch ends for this direction while another configuration
    of the pose continues (a move between branches, the tool not still)."""
    robot = getattr(sixr.Robot, name)()
    qs = np.array([0.2, -0.4, 0.0, 0.3, 0.6, 0.1])
    T0 = robot.fk(qs)
    T1 = T0.copy()
    T1[:3, 3] += np.array(dp) * robot.scale
    res = robot.cartesian_path(np.stack([T0, T1]), q_start=qs)
    assert np.abs(res.q[0] - qs).max() < 1e-12
    (rec,) = [p for p in res.problems_of(NearSingular) if p.unresolved]
    assert isinstance(rec, NearSingular) and rec.s[0] == 0.0
    rm = rec.remedy
    assert rm is not None and rm.action == "reconfigure at start"
    assert rm.self_motion == self_motion
    assert np.abs(robot.fk(rm.q_to) - T0).max() < 1e-12 * robot.scale
    if self_motion:
        d = rm.q_to - qs
        assert abs(d[1] + d[3]) < 1e-12 and np.abs(d[[0, 2, 4, 5]]).max() < 1e-12
    res2 = robot.cartesian_path(np.stack([T0, T1]), q_start=rm.q_to)
    assert res2.breaks == 0 and not [p for p in res2.problems_of(NearSingular) if p.unresolved]


def test_inputs_are_validated() -> None:
    robot = sixr.Robot.seed()
    q0 = np.radians([10, 20, 40, 30, 50, 20])
    T = _line(robot, q0, np.array([0.02, 0, 0]), np.zeros(3))
    with pytest.raises(ValueError, match="q_start"):
        robot.cartesian_path(T, q_start=q0 + 0.1)
    with pytest.raises(ValueError, match="q_start"):
        robot.cartesian_path(T, q_start=np.zeros((2, 6)))
    with pytest.raises(ValueError, match="max_step"):
        robot.cartesian_path(T, max_step=-1.0)
    with pytest.raises(ValueError, match="solver"):
        robot.cartesian_path(T, solver="nope")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="weights"):
        robot.cartesian_path(T, weights=[1, 2, 3])
    with pytest.raises(ValueError, match="poses"):
        robot.cartesian_path(np.zeros((2, 4, 4)))
    with pytest.raises(ValueError, match="vmax"):
        robot.cartesian_path(T, q_start=q0).retime()
    with pytest.raises(ValueError, match="bound"):
        _core.cartesian_follow(
            np.zeros((2, 1, 6)),
            np.ones((2, 1), np.uint8),
            np.full((1, 6), 4.0),
            [-1.0] * 6,
            [1.0] * 6,
            [1.0] * 6,
        )
    with pytest.raises(ValueError, match="valid"):
        _core.cartesian_follow(
            np.zeros((2, 1, 6)),
            np.ones((3, 1), np.uint8),
            np.full((1, 6), 0.1),
            [-1.0] * 6,
            [1.0] * 6,
            [1.0] * 6,
        )


def _gradient_per_piece(s: np.ndarray, q: np.ndarray, gap: np.ndarray) -> np.ndarray:
    """The joint rates as numpy computes them: ``np.gradient`` of each continuous
    piece, one-sided slope for two samples, 0 for one, NaN without a joint vector."""
    m = s.shape[0]
    out = np.full((m, 6), np.nan)
    cut = np.flatnonzero(gap != 0) + 1
    for a, b in zip(np.concatenate([[0], cut]), np.concatenate([cut, [m]]), strict=True):
        if not np.all(np.isfinite(q[a])):
            continue
        if b - a == 1:
            out[a] = 0.0
        elif b - a == 2:
            out[a] = out[a + 1] = (q[a + 1] - q[a]) / (s[a + 1] - s[a])
        else:
            out[a:b] = np.gradient(q[a:b], s[a:b], axis=0)
    return out


def test_joint_rates_equal_numpy_gradient_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    for trial in range(40):
        m = int(rng.integers(1, 300))
        s = np.cumsum(rng.uniform(0.01, 1.0, m))
        if trial % 4 == 0:
            s = np.arange(m) * 0.125  # equal spacings: numpy's scalar case
        q = np.cumsum(rng.normal(0, 0.1, (m, 6)), axis=0)
        gap = rng.choice(np.array([0, 1, 2], np.uint8), m - 1, p=[0.9, 0.05, 0.05])
        q[rng.uniform(size=m) < 0.05] = np.nan
        got = joint_rates(s, q, gap)
        want = _gradient_per_piece(s, q, gap)
        assert got.shape == (m, 6)
        assert got.tobytes() == want.tobytes(), trial
    # A quadratic on uneven spacing: the interior rates are exact, the ends one-sided.
    s = np.array([0.0, 0.5, 2.0, 2.25, 4.0])
    q = np.repeat((s**2)[:, None], 6, axis=1)
    r = joint_rates(s, q, np.zeros(4, np.uint8))
    assert np.allclose(r[1:-1, 0], 2 * s[1:-1], rtol=1e-14)
    assert r[0, 0] == 0.5 and r[-1, 0] == (16.0 - 2.25**2) / 1.75
    with pytest.raises(ValueError, match="gap"):
        joint_rates(s, q, np.zeros(3, np.uint8))


def test_rate_ratio_kernel_equals_the_numpy_expression_bit_for_bit() -> None:
    # _core.cartesian_rate_ratio (the planner's trigger ratios, one Rust pass) against
    # the numpy expression it replaces: abs, the two scalings, maximum (NaN
    # propagating), nan_to_num and the row maximum; with NaN rows, infinities,
    # zeros, signed rates and both with and without a tool speed.
    from sixr import _core

    rng = np.random.default_rng(8)
    m = 2000
    rates = rng.normal(0, 1, (m, 6)) * 10.0 ** rng.uniform(-3, 3, (m, 6))
    rates[rng.uniform(size=m) < 0.05] = np.nan
    rates[rng.uniform(size=(m, 6)) < 0.01] = np.inf
    rates[rng.uniform(size=(m, 6)) < 0.01] = -np.inf
    rates[rng.uniform(size=(m, 6)) < 0.02] = 0.0
    c, thr = 700.0 / 151.3, 20.0
    vmax = np.array([2.0, 1.5, 3.0, 0.5, 4.0, 1.0])
    for speed in (None, 50.0 / 151.3):
        a = np.abs(rates)
        want = a * c / thr
        if speed is not None:
            want = np.maximum(want, a * speed / vmax[None, :])
        want = np.nan_to_num(want)
        extra = () if speed is None else (speed, [float(v) for v in vmax])
        ratio, top = _core.cartesian_rate_ratio(rates, c, thr, *extra)
        assert ratio.tobytes() == want.tobytes()
        assert top.tobytes() == want.max(-1).tobytes()
        assert np.any(top == np.finfo(float).max) and np.any(top == 0.0)
    with pytest.raises(ValueError, match="both or neither"):
        _core.cartesian_rate_ratio(rates, c, thr, 1.0)
