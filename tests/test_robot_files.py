"""Robot documents: to_dict / from_dict, JSON and TOML files, Robot.load, pickling —
round trips bit for bit, the schema's errors."""

from __future__ import annotations

import json
import math
import pickle
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import sixr
from sixr.testing import random_general_arm, random_rigid

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the 3.10 CI run
    import tomli as tomllib


def robots() -> list[sixr.Robot]:
    """Built-ins, random arms with base and tool (both conventions), limits with
    infinities, speed and acceleration limits."""
    rng = np.random.default_rng(1)
    out = [sixr.Robot.builtin(n) for n in sixr.BUILTIN_MODELS]
    for conv in ("modified", "standard"):
        r = random_general_arm(rng, 0.7, convention=conv, offsets=True, base_tool=True)
        spec = r.spec()
        spec.update(
            lower=[-1.0, -np.inf, -2.5, -np.pi, -7.0, -0.1],
            upper=[1.5, np.inf, 0.0, np.pi, 7.0, 0.1],
            vmax=rng.uniform(0.5, 3.0, 6),
            amax=rng.uniform(1.0, 9.0, 6),
            name=f'random "{conv}" arm ∠',
            length_unit="mm",
        )
        out.append(sixr.Robot.from_dh(**spec))
    return out


ROBOTS = robots()


def robot_differences(a: sixr.Robot, b: sixr.Robot) -> list[str]:
    """What differs between two robots: every parameter bit for bit, and the FK."""
    diff = [
        name
        for name in ("alpha", "a", "d", "offset", "lower", "upper", "base", "tool")
        if not np.array_equal(getattr(a, name), getattr(b, name))
    ]
    for name in ("vmax", "amax"):
        va, vb = getattr(a, name), getattr(b, name)
        if not ((va is None and vb is None) or np.array_equal(va, vb)):
            diff.append(name)
    for name in ("name", "convention", "length_unit", "solver"):
        if getattr(a, name) != getattr(b, name):
            diff.append(name)
    q = np.random.default_rng(2).uniform(-3, 3, (50, 6))
    if not np.array_equal(a.fk(q), b.fk(q)):
        diff.append("fk")
    return diff


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_dict_round_trip_is_exact(robot: sixr.Robot) -> None:
    d = robot.to_dict()
    back = sixr.Robot.from_dict(d)
    assert not robot_differences(robot, back)
    assert back.to_dict() == d


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_file_round_trip_is_exact(robot: sixr.Robot, suffix: str, tmp_path: Path) -> None:
    path = robot.save(tmp_path / f"arm{suffix}")
    assert path == tmp_path / f"arm{suffix}"
    assert not robot_differences(robot, sixr.Robot.load(path))
    assert not robot_differences(robot, sixr.Robot.load(str(path)))


def test_files_are_standard_json_and_toml(tmp_path: Path) -> None:
    """Other tools read the files: strict JSON (no Infinity/NaN tokens) and TOML that
    tomllib parses to the same values as to_dict."""
    robot = ROBOTS[-1]
    d = robot.to_dict()

    def no_constants(token: str) -> Any:
        raise AssertionError(f"non-standard JSON token {token}")

    text = robot.save(tmp_path / "r.json").read_text()
    parsed = json.loads(text, parse_constant=no_constants)
    assert parsed["limits"]["lower"][1] == "-inf" and parsed["limits"]["upper"][1] == "inf"
    assert parsed["dh"] == d["dh"] and parsed["base"] == d["base"]
    toml = tomllib.loads(robot.save(tmp_path / "r.toml").read_text())
    assert toml == d
    assert math.isinf(toml["limits"]["lower"][1])


def test_degrees_and_defaults() -> None:
    """A hand-written document in degrees: the seed robot's Table I."""
    doc = {
        "version": 1,
        "name": "seed by hand",
        "length_unit": "mm",
        "angle_unit": "deg",
        "dh": {
            "alpha": [0, -90, 90, -90, 90, -90],
            "a": [0, 0, 0, 0, 0, 0],
            "d": [366.5, 242, 0, 356, 0, 280],
        },
        "limits": {
            "lower": [-180, -120, -120, -120, -180, -180],
            "upper": [180, 120, 120, 120, 180, 180],
            "vmax": ["inf", 90, 90, 180, 180, "+inf"],
        },
    }
    robot = sixr.Robot.from_dict(doc)
    seed = sixr.Robot.seed()
    q = np.random.default_rng(3).uniform(-2, 2, (20, 6))
    np.testing.assert_allclose(robot.fk(q), seed.fk(q), atol=1e-12 * seed.scale)
    np.testing.assert_allclose(robot.lower, seed.lower, rtol=1e-15)
    assert robot.vmax is not None
    np.testing.assert_allclose(robot.vmax, np.radians([np.inf, 90, 90, 180, 180, np.inf]))
    assert robot.offset.tolist() == [0.0] * 6 and robot.amax is None
    assert np.array_equal(robot.base, np.eye(4)) and robot.convention == "modified"


def test_pickle_is_exact_with_base_and_tool() -> None:
    """The core re-orthonormalises base and tool, which changes the last bits when
    repeated; a pickled robot rebuilds from the matrices as first given."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        r = sixr.Robot.from_dh(
            alpha=rng.normal(size=6),
            a=rng.normal(size=6),
            d=rng.normal(size=6),
            base=random_rigid(rng, 2.0),
            tool=random_rigid(rng, 0.5),
        )
        assert not robot_differences(r, pickle.loads(pickle.dumps(r)))
        assert not robot_differences(r, sixr.Robot.from_dh(**r.spec()))


def test_load_builtin_names_and_urdf(tmp_path: Path) -> None:
    assert sixr.Robot.load("ur5").name == "ur5"
    with pytest.raises(ValueError, match="base_link and tip_link apply to URDF files only"):
        sixr.Robot.load("ur5", tip_link="tool0")
    with pytest.raises(ValueError, match=r"expected a built-in model \(seed, puma560"):
        sixr.Robot.load("ur6")
    with pytest.raises(ValueError, match=r"ending in \.json, \.toml, \.urdf, got 'arm\.yaml'"):
        sixr.Robot.load("arm.yaml")
    with pytest.raises(FileNotFoundError):
        sixr.Robot.load(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match=r"written to \.json or \.toml"):
        sixr.Robot.seed().save(tmp_path / "seed.urdf")


def doc_with(**changes: Any) -> dict[str, Any]:
    d = sixr.Robot.seed().to_dict()
    for key, value in changes.items():
        if "__" in key:
            table, sub = key.split("__")
            d[table] = {**d[table], sub: value}
        elif value is None:
            d.pop(key)
        else:
            d[key] = value
    return d


@pytest.mark.parametrize(
    ("doc", "match"),
    [
        (doc_with(version=2), r"version: this sixr reads schema version 1, got 2"),
        (doc_with(version=None), r"version: this sixr reads schema version 1, got None"),
        (doc_with(format="urdf"), r"format: expected 'sixr-robot', got 'urdf'"),
        (doc_with(ofset=[0] * 6), r"unknown key\(s\) 'ofset'; allowed: format, version"),
        (doc_with(dh__alpha=[0] * 5), r"dh\.alpha: expected a list of 6 numbers"),
        (doc_with(dh__d=[0, 0, 0, 0, 0, "x"]), r"dh\.d\[5\]: expected a number \(or 'inf'"),
        (
            doc_with(dh__theta=[0] * 6),
            r"dh: unknown key\(s\) 'theta'; allowed: alpha, a, d, offset",
        ),
        (doc_with(limits__vmax=[1, 1, 1, 1, 1, True]), r"limits\.vmax\[5\]: expected a number"),
        (doc_with(limits__lower=[4.0] * 6), r"lower limit 4 > upper limit"),
        (doc_with(angle_unit="grad"), r"angle_unit: expected 'rad' or 'deg', got 'grad'"),
        (doc_with(length_unit="furlong"), r"length_unit: expected one of m, cm, mm"),
        (doc_with(base=[[1, 0, 0], [0, 1, 0], [0, 0, 1]]), r"base: expected a 4x4 matrix"),
        (doc_with(tool=[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), r"tool"),
        (doc_with(convention="craig"), r"convention: expected 'modified' or 'standard'"),
        (doc_with(name=3), r"name: expected a string, got 3"),
        ({"version": 1, "dh": {"alpha": [0] * 6}}, r"dh: missing a, d"),
    ],
)
def test_schema_errors(doc: dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        sixr.Robot.from_dict(doc)


def test_file_errors_name_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("version = 1\n[dh]\nalpha = [0, 0")
    with pytest.raises(ValueError, match=r"bad\.toml: not valid TOML"):
        sixr.Robot.load(bad)
    bad = tmp_path / "bad.json"
    bad.write_text('{"version": 1, "dh": {"alpha": [0, 0, 0, 0, 0, 0], "a": [1, 0, 0, 0, 0, 0]}}')
    with pytest.raises(ValueError, match=r"bad\.json: dh: missing d"):
        sixr.Robot.load(bad)
