"""Shared fixtures and settings of the test suite (the shared helpers, random arms
and IK checks, are the public :mod:`sixr.testing`).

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
