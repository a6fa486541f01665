"""Shared fixtures and helpers of the test suite.

Hypothesis profiles: ``HYPOTHESIS_PROFILE=ci`` (default: fixed seed, modest example
counts) or ``thorough`` (many more examples). ``SIXR_TEST_N`` scales the random
round-trip sizes of the IK tests.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import sixr

settings.register_profile(
    "ci",
    max_examples=60,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

#: Poses per robot in the random IK round trips (10^5 by default; SIXR_TEST_N changes it).
N_POSES = int(os.environ.get("SIXR_TEST_N", "100000"))

SPECIAL_ANGLES = np.array([0.0, np.pi / 2, -np.pi / 2, np.pi])


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise |a − b| modulo 2π, in [0, π]."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def random_rigid(rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    """A random rigid transform (4, 4): QR-based rotation, translation ~ scale."""
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    T = np.eye(4)
    T[:3, :3] = Q
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def random_robot(
    rng: np.random.Generator,
    convention: str = "modified",
    scale: float = 1.0,
    base_tool: bool = True,
) -> sixr.Robot:
    """A random general 6R arm: every a, alpha, d and offset nonzero."""
    sign = rng.choice([-1.0, 1.0], 6)
    return sixr.Robot.from_dh(
        alpha=rng.uniform(0.2, 2.9, 6) * sign,
        a=rng.uniform(0.1, 1.0, 6) * scale * rng.choice([-1.0, 1.0], 6),
        d=rng.uniform(0.1, 1.0, 6) * scale * rng.choice([-1.0, 1.0], 6),
        offset=rng.uniform(0.1, 1.0, 6) * rng.choice([-1.0, 1.0], 6),
        convention=convention,
        base=random_rigid(rng, scale) if base_tool else None,
        tool=random_rigid(rng, 0.3 * scale) if base_tool else None,
    )


def sample_joints(
    rng: np.random.Generator, robot: sixr.Robot, n: int, special: float = 0.1
) -> np.ndarray:
    """n joint vectors inside the limits (clipped to ±π), a fraction of the entries set
    to the special angles 0, ±π/2, π (when inside the limits)."""
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    q = rng.uniform(lo, hi, (n, 6))
    mask = rng.random((n, 6)) < special
    s = rng.choice(SPECIAL_ANGLES, (n, 6))
    ok = (s >= robot.lower) & (s <= robot.upper)
    q[mask & ok] = s[mask & ok]
    return q


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(params=sixr.BUILTIN_MODELS)
def builtin(request: pytest.FixtureRequest) -> sixr.Robot:
    return sixr.Robot.builtin(request.param)


@pytest.fixture(scope="session")
def dask_cluster() -> Iterator[Any]:
    """A distributed LocalCluster of two single-threaded worker processes (each with a
    one-thread rayon pool), shared by the tests that need one."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        env={"RAYON_NUM_THREADS": "1"},
    ) as cluster:
        yield cluster
