"""Shared helpers of the trajectory tests (``test_traj.py``, ``test_traj_limits.py``).

``SIXR_TRAJ_EXAMPLES`` sets the hypothesis examples per property (else the profile of
``conftest.py``).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import settings

from sixr import reference as R
from sixr import traj

_EXAMPLES = os.environ.get("SIXR_TRAJ_EXAMPLES")
prop = settings(max_examples=int(_EXAMPLES)) if _EXAMPLES else settings(deadline=None)
DEG = np.pi / 180
IMPLS = [pytest.param(traj, id="rust"), pytest.param(R.traj, id="reference")]


def assert_close(a: np.ndarray, b: np.ndarray, rtol: float = 1e-9) -> None:
    """|a − b| ≤ rtol · (1 + max |b|), with the worst entry in the message."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    err = np.max(np.abs(a - b)) if a.size else 0.0
    assert err <= rtol * (1.0 + (np.max(np.abs(b)) if b.size else 0.0)), err


def random_move(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    q0 = rng.uniform(-3, 3, n)
    qf = rng.uniform(-3, 3, n)
    still = rng.random(n) < 0.2  # some joints do not move
    qf[still] = q0[still]
    return q0, qf


def random_points(rng: np.random.Generator, k: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    pts = rng.uniform(-3, 3, (k, n))
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 1.5, k - 1))])
    return pts, times
