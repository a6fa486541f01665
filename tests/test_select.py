"""Choosing a solution: limits with wrap, nearest to a reference, sequences, minimum time."""

from __future__ import annotations

import numpy as np
import pytest

import sixr
from sixr.testing import angle_diff, random_joints


@pytest.mark.parametrize("name", ["seed", "puma560", "irb2400"])
def test_ik_nearest_recovers_the_generating_vector(name: str, rng: np.random.Generator) -> None:
    builtin = sixr.Robot.builtin(name)
    q = random_joints(rng, builtin, 2000, special=0.0)
    got = builtin.ik_nearest(builtin.fk(q), q)
    ok = np.isfinite(got).all(-1)
    assert ok.mean() > 0.99
    # Chosen values are the real joint values (not wrapped) inside the limits.
    assert ((got[ok] >= builtin.lower - 1e-12) & (got[ok] <= builtin.upper + 1e-12)).all()
    assert np.percentile(np.abs(got[ok] - q[ok]).max(-1), 99) < 1e-9


def test_limits_pick_the_reachable_equivalent() -> None:
    robot = sixr.Robot.puma560()
    q = np.radians([10, 190, -20, 30, 40, 50])  # joint 2 at 190° (inside [−45, 225])
    got = robot.ik_nearest(robot.fk(q), np.radians([0, 180, 0, 0, 0, 0]))
    np.testing.assert_allclose(got, q, atol=1e-9)
    # Without limits the nearest equivalent to the reference is returned as is.
    free = robot.ik_nearest(robot.fk(q), np.radians([0, -170, 0, 0, 0, 0]), limits=False)
    np.testing.assert_allclose(free[1], np.radians(-170), atol=1e-9)


def test_two_way_reachable_joint_takes_the_nearer_way() -> None:
    robot = sixr.Robot.irb2400()  # joint 6 range ±400°
    q = np.radians([5, 10, 15, 20, 25, 30])
    T = robot.fk(q)
    near_plus = robot.ik_nearest(T, np.radians([5, 10, 15, 20, 25, 360]))
    assert abs(np.degrees(near_plus[5]) - 390) < 1e-6
    near_minus = robot.ik_nearest(T, np.radians([5, 10, 15, 20, 25, -300]))
    assert abs(np.degrees(near_minus[5]) + 330) < 1e-6
    # All equivalents inside the limits are available on request.
    eq = robot.equivalents(q)
    assert eq.shape[0] == 3 * 1 * 1  # joint 6: 30°, 390°, −330°; joint 4: only 20°
    assert {round(v) for v in np.degrees(eq[:, 5])} == {30, 390, -330}


def test_reference_far_outside_the_limits_still_finds_the_equivalent_inside() -> None:
    # IRB 2400 joint 6 spans ±400°: a reference several turns away (e.g. an unwrapped
    # encoder count) must still get the in-limit equivalent nearest to it.
    robot = sixr.Robot.irb2400()
    q = np.radians([5, 10, 15, 20, 25, 30])
    T = robot.fk(q)
    for ref6, want in [(1500, 390), (-1500, -330), (3 * 360 + 30, 390)]:
        got = robot.ik_nearest(T, np.radians([5, 10, 15, 20, 25, ref6]))
        assert abs(np.degrees(got[5]) - want) < 1e-6, (ref6, np.degrees(got[5]))


def test_sequential_selection_keeps_the_branch() -> None:
    robot = sixr.Robot.seed()
    t = np.linspace(0, 1, 300)[:, None]
    q = np.array([0.1, 0.3, 0.8, -0.4, 0.9, 0.2]) + t * np.array([1.2, -0.5, 0.4, 2.0, -0.5, 1.5])
    path = robot.ik_nearest(robot.fk(q), q[0], sequential=True)
    np.testing.assert_allclose(path, q, atol=1e-9)
    # Per-row references of a neighbouring branch would jump; the sequence does not.
    assert np.abs(np.diff(path, axis=0)).max() < 0.05


def test_time_criterion_prefers_the_faster_move() -> None:
    robot = sixr.Robot.puma560()
    T = robot.fk(np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.1]))
    sol = robot.ik(T)
    ref = np.zeros(6)
    vmax = np.array([1.0, 1.0, 1.0, 50.0, 50.0, 50.0])  # a fast wrist
    pick = robot.select(sol, ref, criterion="time", vmax=vmax)
    # Independent check: the move time of every candidate, by brute force.
    times = []
    for k in np.flatnonzero(sol.valid & sol.within_limits):
        e = robot.equivalents(sol.q[k])
        dist = np.abs(e - ref)
        times.append((dist / vmax).max(-1).min())
    assert pick.cost == pytest.approx(min(times))
    with pytest.raises(ValueError, match="vmax"):
        robot.select(sol, ref, criterion="time")


def test_weights_change_the_choice() -> None:
    robot = sixr.Robot.puma560()
    T = robot.fk(np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.1]))
    sol = robot.ik(T)
    ref = np.array([0.3, -0.4, 0.5, 0.2 + np.pi, -0.6, -0.1 + np.pi])  # the flipped wrist
    # (θ4 + π = 191° is outside the Puma's joint-4 range: compare without limits.)
    plain = robot.select(sol, ref, limits=False)
    assert angle_diff(plain.q, ref).max() < 1e-9
    limited = robot.select(sol, ref)
    assert angle_diff(limited.q, ref).max() > 1.0
    arm_heavy = robot.select(sol, ref, weights=[1, 1, 1, 0, 0, 0], limits=False)
    assert arm_heavy.cost == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="weights"):
        robot.select(sol, ref, weights=[1, 1, 1, -1, 1, 1])


def test_nothing_qualifies_gives_nan_rows() -> None:
    robot = sixr.Robot.seed()
    T = robot.fk(np.zeros((2, 6)))
    T[1, :3, 3] *= 5
    got = robot.ik_nearest(T, np.zeros(6))
    assert np.isfinite(got[0]).all() and np.isnan(got[1]).all()
