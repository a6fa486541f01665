"""The Python/Rust boundary: shapes, dtypes, layouts, N = 0/1, errors, robot validation."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import sixr
from sixr import _core


@pytest.fixture
def robot() -> sixr.Robot:
    return sixr.Robot.puma560()


def test_single_and_batch_shapes(robot: sixr.Robot) -> None:
    assert robot.fk(np.zeros(6)).shape == (4, 4)
    assert robot.fk(np.zeros((1, 6))).shape == (1, 4, 4)
    assert robot.fk(np.zeros((0, 6))).shape == (0, 4, 4)
    assert robot.jacobian(np.zeros((0, 6))).shape == (0, 6, 6)
    sol = robot.ik(np.zeros((0, 4, 4)))
    assert sol.q.shape == (0, 8, 6) and sol.count.shape == (0,)
    assert robot.ik_nearest(np.zeros((0, 4, 4)), np.zeros(6)).shape == (0, 6)


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((3, 7)), np.zeros((2, 3, 6)), np.zeros(())])
def test_wrong_joint_shapes_name_the_expected_shape(robot: sixr.Robot, bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\) or \(N, 6\)"):
        robot.fk(bad)
    with pytest.raises(ValueError, match="shape"):
        robot.jacobian(bad)


@pytest.mark.parametrize("bad", [np.zeros((4, 3)), np.zeros((2, 4, 3)), np.zeros(16)])
def test_wrong_pose_shapes_name_the_expected_shape(robot: sixr.Robot, bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match=r"T: expected shape \(4, 4\) or \(N, 4, 4\)"):
        robot.ik(bad)


def test_other_layouts_and_dtypes_are_converted(
    robot: sixr.Robot, rng: np.random.Generator
) -> None:
    q = rng.uniform(-3, 3, (20, 6))
    want = robot.fk(q)
    np.testing.assert_array_equal(robot.fk(q.tolist()), want)  # lists
    np.testing.assert_array_equal(robot.fk(np.asfortranarray(q)), want)  # Fortran order
    big = np.zeros((40, 6))
    big[::2] = q
    np.testing.assert_array_equal(robot.fk(big[::2]), want)  # strided view
    np.testing.assert_allclose(
        robot.fk(q.astype(np.float32)), robot.fk(q.astype(np.float32).astype(float))
    )
    np.testing.assert_array_equal(
        robot.fk(np.zeros((2, 6), dtype=np.int64)), robot.fk(np.zeros((2, 6)))
    )
    with pytest.raises(ValueError, match="real numbers"):
        robot.fk(np.zeros(6, dtype=complex))


def test_nan_and_inf_joints_raise_naming_the_row(robot: sixr.Robot) -> None:
    q = np.zeros((10, 6))
    q[7, 2] = np.nan
    with pytest.raises(ValueError, match="row 7"):
        robot.fk(q)
    q[7, 2] = 0.0
    q[3, 0] = np.inf
    with pytest.raises(ValueError, match="row 3"):
        robot.jacobian(q)


def test_raw_core_is_strict_with_clear_messages(robot: sixr.Robot) -> None:
    core = robot._core
    with pytest.raises(ValueError, match="float64 numpy array of shape"):
        core.fk([[0.0] * 6])
    with pytest.raises(ValueError, match="float64"):
        core.fk(np.zeros((2, 6), dtype=np.float32))
    with pytest.raises(ValueError, match="C-contiguous"):
        core.fk(np.asfortranarray(np.zeros((3, 6))))
    with pytest.raises(ValueError, match=r"expected shape \(N, 6\)"):
        core.fk(np.zeros((3, 5)))
    with pytest.raises(ValueError, match="solver"):
        core.ik(np.zeros((1, 4, 4)), "magic")


def test_bad_pose_rows_get_invalid_status_and_the_rest_is_solved(robot: sixr.Robot) -> None:
    T = robot.fk(np.array([[0.1, -0.5, 0.4, 0.3, 0.6, -0.2]] * 5))
    T[1, 0, 3] = np.nan  # NaN
    T[2, 1, 1] = np.inf  # inf
    T[3, :3, :3] *= 1.01  # not orthonormal
    T[4, 3] = [0, 0, 1, 1]  # bottom row wrong
    good = robot.fk(np.array([0.1, -0.5, 0.4, 0.3, 0.6, -0.2]))
    sol = robot.ik(np.concatenate([T, good[None]]))
    assert list(sol.status[1:5]) == [sixr.Status.INVALID] * 4
    assert (sol.count[1:5] == 0).all() and np.isnan(sol.q[1:5]).all()
    assert sol.count[0] > 0 and sol.count[5] > 0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"alpha": [0.0] * 5}, "alpha: expected 6 values"),
        ({"d": [0, 0, np.nan, 0, 0, 0]}, "`d`.*not finite"),
        ({"a": [0, 0, 0, np.inf, 0, 0]}, "`a`.*not finite"),
        ({"lower": [1.0] * 6, "upper": [-1.0] * 6}, "lower limit"),
        ({"vmax": [1, 1, 0, 1, 1, 1]}, "vmax"),
        ({"tool": np.diag([2.0, 1, 1, 1])}, "`tool`.*rigid"),
        ({"base": np.zeros((3, 3))}, r"base: expected a \(4, 4\)"),
        ({"convention": "craig"}, "convention"),
        ({"a": [0.0] * 6, "d": [0.0] * 6}, "zero"),
    ],
)
def test_from_dh_validation_names_the_parameter(kwargs: dict, match: str) -> None:
    args = {"alpha": [0.1] * 6, "a": [0.2] * 6, "d": [0.3] * 6}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        sixr.Robot.from_dh(**args)


def test_invalid_robot_error_is_a_value_error() -> None:
    with pytest.raises(sixr.InvalidRobotError):
        sixr.Robot.from_dh([0.1] * 6, [0.2] * 6, [np.nan] * 6)
    assert issubclass(sixr.InvalidRobotError, ValueError)
    assert issubclass(sixr.KinematicsError, ValueError)


def test_unknown_builtin_and_direct_construction() -> None:
    with pytest.raises(ValueError, match="available: seed, puma560, ur5, irb2400"):
        sixr.Robot.builtin("r2d2")
    with pytest.raises(TypeError, match="from_dh"):
        sixr.Robot()


def test_robot_is_immutable_and_picklable(robot: sixr.Robot, rng: np.random.Generator) -> None:
    with pytest.raises(AttributeError):
        robot.name = "x"  # type: ignore[misc]
    clone = pickle.loads(pickle.dumps(robot))
    q = rng.uniform(-3, 3, (10, 6))
    np.testing.assert_array_equal(clone.fk(q), robot.fk(q))
    assert clone.name == robot.name and clone.solver == robot.solver


def test_parameters_round_trip(robot: sixr.Robot) -> None:
    spec = robot.spec()
    again = sixr.Robot.from_dh(**spec)
    for key in ("alpha", "a", "d", "offset", "lower", "upper", "base", "tool"):
        np.testing.assert_array_equal(getattr(again, key), getattr(robot, key))
    assert again.convention == "standard"


def test_nearly_rigid_base_is_reorthonormalised() -> None:
    base = np.eye(4)
    base[0, 1] = 1e-8
    r = sixr.Robot.from_dh([0.1] * 6, [0.2] * 6, [0.3] * 6, base=base)
    R = r.base[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)


def test_version_and_module_exports() -> None:
    assert sixr.__version__ == _core.__version__
    for name in sixr.__all__:
        assert hasattr(sixr, name)


def test_progress_reports_chunks_and_results_are_unchanged(robot: sixr.Robot) -> None:
    from sixr import _progress

    q = np.random.default_rng(3).uniform(-2, 2, (_progress.CHUNK * 2 + 5, 6))
    calls: list[tuple[int, int]] = []
    T = robot.fk(q, progress=lambda d, t: calls.append((d, t)))
    np.testing.assert_array_equal(T, robot.fk(q))
    assert calls == [
        (_progress.CHUNK, q.shape[0]),
        (2 * _progress.CHUNK, q.shape[0]),
        (q.shape[0], q.shape[0]),
    ]
    calls.clear()
    few = T[: _progress.CHUNK + 3]
    sol = robot.ik(few, progress=lambda d, t: calls.append((d, t)))
    plain = robot.ik(few)
    np.testing.assert_array_equal(sol.q, plain.q)
    np.testing.assert_array_equal(sol.count, plain.count)
    assert calls[-1] == (few.shape[0], few.shape[0]) and len(calls) == 2


def test_progress_bar_goes_to_stderr(robot: sixr.Robot, capsys: pytest.CaptureFixture[str]) -> None:
    robot.fk(np.zeros((10, 6)), progress=True)
    err = capsys.readouterr().err
    assert "sixr fk" in err and "100.0%" in err


def test_fk_out_buffer(robot: sixr.Robot, rng: np.random.Generator) -> None:
    q = rng.uniform(-3, 3, (100, 6))
    buf = np.full((100, 4, 4), np.nan)
    res = robot.fk(q, out=buf)
    assert res is buf or np.shares_memory(res, buf)
    np.testing.assert_array_equal(buf, robot.fk(q))
    for bad in (
        np.zeros((99, 4, 4)),
        np.zeros((100, 4, 4), np.float32),
        np.zeros((100, 4, 8))[..., :4],
        np.zeros((4, 4, 100)).T,
    ):
        with pytest.raises(ValueError, match="out: expected"):
            robot.fk(q, out=bad)


def test_misaligned_buffers_are_copied() -> None:
    """A C-contiguous but misaligned float64 buffer (as unpickled dask task arguments
    can be) is copied, not refused."""
    buf = np.zeros(6 * 8 + 1, np.uint8)
    q = np.frombuffer(buf.data[1:], dtype=np.float64)
    assert not q.flags.aligned and q.flags.c_contiguous
    robot = sixr.Robot.ur5()
    np.testing.assert_array_equal(robot.fk(q), robot.fk(np.zeros(6)))
    T = np.frombuffer(bytearray(1) + robot.fk(np.zeros(6)).tobytes(), np.float64, offset=1)
    assert robot.ik(T.reshape(4, 4)).count > 0
