"""Robot.from_urdf: FK against an independent FK of the file's chain, real robot files,
limits, classification, and the errors for chains that are not 6R."""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import sixr
from sixr.testing import angle_diff

# ---------------------------------------------------------------- the test's own FK


def urdf_chain(text: str, base: str, tip: str) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """The joint chain base → tip of a URDF document, read independently of sixr:
    (origin transform, unit axis or None for a fixed joint) per joint, with scipy's
    rotations for the origins' rpy (extrinsic x-y-z)."""
    root = ET.fromstring(text)
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}  # type: ignore[union-attr]
    joints = []
    link = tip
    while link != base:
        j = by_child[link]
        joints.append(j)
        link = j.find("parent").get("link")  # type: ignore[union-attr]
    chain: list[tuple[np.ndarray, np.ndarray | None]] = []
    for j in reversed(joints):
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        O = np.eye(4)
        O[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
        O[:3, 3] = xyz
        axis = None
        if j.get("type") in ("revolute", "continuous"):
            ax = j.find("axis")
            axis = np.array(
                [float(v) for v in (ax.get("xyz") if ax is not None else "1 0 0").split()]
            )
            axis /= np.linalg.norm(axis)
        chain.append((O, axis))
    assert sum(a is not None for _, a in chain) == 6
    return chain


def urdf_fk(chain: list[tuple[np.ndarray, np.ndarray | None]], q: np.ndarray) -> np.ndarray:
    """FK of a chain from :func:`urdf_chain`: compose origins and axis rotations."""
    T = np.eye(4)
    k = 0
    for O, axis in chain:
        T = T @ O
        if axis is not None:
            R = np.eye(4)
            R[:3, :3] = Rotation.from_rotvec(axis * q[k]).as_matrix()
            T = T @ R
            k += 1
    return T


def fk_error(robot: sixr.Robot, text: str, base: str, tip: str, q: np.ndarray) -> float:
    """max over q of max(|Δp|, L·|ΔR|) between sixr's FK and the test's URDF FK."""
    chain = urdf_chain(text, base, tip)
    T = robot.fk(q)
    err = 0.0
    for qi, Ti in zip(q, T, strict=True):
        ref = urdf_fk(chain, qi)
        err = max(
            err,
            float(np.abs(ref[:3, 3] - Ti[:3, 3]).max()),
            robot.scale * float(np.abs(ref[:3, :3] - Ti[:3, :3]).max()),
        )
    return err


# ------------------------------------------------------------ synthetic URDF chains


def _vec(v: np.ndarray) -> str:
    return " ".join(repr(float(x)) for x in v)


def joint_xml(name: str, jtype: str, parent: str, child: str, xyz, rpy, axis=None, extra="") -> str:
    s = f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
    s += f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'
    if axis is not None:
        s += f'<axis xyz="{_vec(axis)}"/>'
    if jtype == "revolute":
        s += '<limit lower="-3.0" upper="2.5" velocity="2.0" effort="10"/>'
    return s + extra + "</joint>"


def chain_xml(joints: list[tuple], name: str = "synthetic") -> str:
    """A URDF document of a serial chain: each item (type, xyz, rpy, axis)."""
    links = [f'<link name="l{i}"/>' for i in range(len(joints) + 1)]
    js = [
        joint_xml(f"j{i}", t, f"l{i}", f"l{i + 1}", xyz, rpy, axis)
        for i, (t, xyz, rpy, axis) in enumerate(joints)
    ]
    return f'<robot name="{name}">' + "".join(links + js) + "</robot>"


def random_chain(rng: np.random.Generator, kind: str) -> list[tuple]:
    """Six revolute joints with random origins and axes (and fixed joints: between
    them for ``kind="general"``, before and after always); other kinds add structure:
    parallel / intersecting / coincident / antiparallel consecutive axes."""
    out: list[tuple] = [("fixed", rng.uniform(-0.5, 0.5, 3), rng.uniform(-3, 3, 3), None)]
    prev = np.zeros(3)
    for i in range(6):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        xyz = rng.uniform(-0.5, 0.5, 3)
        rpy = rng.uniform(-3, 3, 3)
        if kind == "parallel" and i in (2, 3):
            # UR-like: no rotation between the joint frames, the same local axis.
            axis, rpy = prev, np.zeros(3)
        if kind == "intersecting" and i >= 4:
            xyz = np.zeros(3)  # axes 4, 5, 6 meet at the origin of joint 4's frame
        if kind == "coincident" and i == 3:
            axis, rpy, xyz = prev, np.zeros(3), 0.3 * prev  # along the previous axis
        if kind == "antiparallel" and i == 2:
            axis, rpy = -prev, np.zeros(3)
        jtype = "continuous" if rng.random() < 0.2 else "revolute"
        out.append((jtype, xyz, rpy, axis))
        prev = axis
        if kind == "general" and i < 5 and rng.random() < 0.4:
            out.append(("fixed", rng.uniform(-0.3, 0.3, 3), rng.uniform(-3, 3, 3), None))
    out.append(("fixed", rng.uniform(-0.2, 0.2, 3), rng.uniform(-3, 3, 3), None))
    return out


KINDS = ("general", "parallel", "intersecting", "coincident", "antiparallel")


@pytest.mark.parametrize("kind", KINDS)
def test_fk_equals_the_urdf_chain(kind: str) -> None:
    rng = np.random.default_rng(KINDS.index(kind))
    for trial in range(8):
        joints = random_chain(rng, kind)
        text = chain_xml(joints)
        if kind == "coincident":
            # Axes 3 and 4 coincide: five independent joints. Such an arm is refused
            # at construction, naming the joints that move together (issue 16 §5).
            with pytest.raises(sixr.InvalidRobotError, match="joints 3, 4"):
                sixr.Robot.from_urdf(text, tip_link=f"l{len(joints)}")
            continue
        robot = sixr.Robot.from_urdf(text, tip_link=f"l{len(joints)}")
        q = rng.uniform(-np.pi, np.pi, (50, 6))
        err = fk_error(robot, text, "l0", f"l{len(joints)}", q)
        assert err <= 1e-12 * robot.scale, (kind, trial, err, robot.scale)


def test_structure_is_found() -> None:
    """Parallel and intersecting axes come out exact (a = 0, α = 0) and the classifier
    sees them."""
    rng = np.random.default_rng(3)
    par = sixr.Robot.from_urdf(chain_xml(random_chain(rng, "parallel")))
    assert par.alpha[2] == 0.0 and par.alpha[3] == 0.0  # axes 2 ∥ 3 ∥ 4
    assert par.solver == "parallel"
    sph = sixr.Robot.from_urdf(chain_xml(random_chain(rng, "intersecting")))
    assert sph.a[4] == 0.0 and sph.a[5] == 0.0 and sph.d[4] == 0.0
    assert sph.solver == "spherical"


def test_string_bytes_and_path(tmp_path: Path) -> None:
    text = chain_xml(random_chain(np.random.default_rng(4), "general"))
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    q = np.random.default_rng(5).uniform(-3, 3, (20, 6))
    T = [sixr.Robot.from_urdf(src).fk(q) for src in (text, text.encode(), path, str(path))]
    for other in T[1:]:
        assert np.array_equal(T[0], other)
    r = sixr.Robot.load(path)
    assert np.array_equal(r.fk(q), T[0]) and r.length_unit == "m" and r.name == "synthetic"


def test_limits_velocity_and_continuous() -> None:
    joints = random_chain(np.random.default_rng(6), "general")
    joints = [j for j in joints if j[0] != "fixed"]
    joints[1] = ("continuous", *joints[1][1:])
    joints[0] = ("revolute", *joints[0][1:])
    robot = sixr.Robot.from_urdf(chain_xml(joints))
    kinds = [j[0] for j in joints]
    for i, k in enumerate(kinds):
        if k == "continuous":
            assert robot.lower[i] == -np.inf and robot.upper[i] == np.inf
        else:
            assert robot.lower[i] == -3.0 and robot.upper[i] == 2.5
    # velocity="2.0" on revolute joints; continuous joints here have no <limit>
    assert robot.vmax is not None
    expect = [2.0 if k == "revolute" else np.inf for k in kinds]
    assert robot.vmax.tolist() == expect


def test_nearly_parallel_axes_are_made_parallel_with_a_warning() -> None:
    """Axes 5e-11 rad from parallel (the order of a truncated π/2 in a file): modelled
    as parallel, so the closed form applies; the FK deviation is reported."""
    rng = np.random.default_rng(7)
    joints = random_chain(rng, "parallel")
    movable = [i for i, j in enumerate(joints) if j[0] != "fixed"]
    i3 = movable[2]  # the third revolute joint: tilt its frame by 5e-11 rad
    t, xyz, rpy, axis = joints[i3]
    perp = np.cross(axis, [0.3, 0.4, 0.5])
    joints[i3] = (t, xyz, rpy, axis + 5e-11 * perp / np.linalg.norm(perp))
    text = chain_xml(joints)
    tip = f"l{len(joints)}"
    with pytest.warns(UserWarning, match=r"'j\d' and 'j\d' \(5\.0e-11 rad from parallel\)"):
        robot = sixr.Robot.from_urdf(text, tip_link=tip)
    assert robot.solver == "parallel"
    q = rng.uniform(-3, 3, (30, 6))
    err = fk_error(robot, text, "l0", tip, q)
    assert 1e-12 * robot.scale < err < 1e-9 * robot.scale
    # without snapping, the exact table has its common normals ~1/angle away
    with pytest.warns(UserWarning, match="ill-conditioned"):
        exact = sixr.Robot.from_urdf(text, tip_link=tip, parallel_tol=0.0)
    assert np.abs(exact.d).max() > 1e6


# ------------------------------------------------------------------- real robot files


def robot_file(name: str) -> Path:
    """A URDF of the example-robot-data package (in the "test" extra)."""
    dist = importlib.metadata.distribution("example-robot-data")
    hits = [f for f in dist.files or () if str(f).endswith("/" + name)]
    assert hits, f"example-robot-data has no {name}"
    return Path(str(dist.locate_file(hits[0])))


UR_FILES = [
    ("ur3_robot.urdf", "base_link", "tool0"),
    ("ur5_robot.urdf", "base_link", "tool0"),
    ("ur10_robot.urdf", "base_link", "tool0"),
    ("ur5_robot.urdf", "world", "ee_link"),
    ("ur5_joint_limited_robot.urdf", "base_link", "wrist_3_link"),
    ("ur10_joint_limited_robot.urdf", "base_link", "tool0"),
]


@pytest.mark.parametrize(("name", "base", "tip"), UR_FILES)
def test_universal_robots_files(name: str, base: str, tip: str) -> None:
    path = robot_file(name)
    text = path.read_text()
    robot = sixr.Robot.from_urdf(path, base_link=base, tip_link=tip)
    assert robot.solver == "parallel", (robot.alpha, robot.a, robot.d)
    rng = np.random.default_rng(8)
    q = rng.uniform(-np.pi, np.pi, (200, 6))
    assert fk_error(robot, text, base, tip, q) <= 1e-12 * robot.scale
    # IK: every solution verified by FK; the generating q is always found
    T = robot.fk(q)
    sol = robot.ik(T)
    assert sol.solver == "parallel"
    assert (sol.residual[sol.valid] <= 1e-10 * robot.scale).all()
    d = np.where(sol.valid, angle_diff(sol.q, q[:, None]).max(-1), np.inf).min(-1)
    assert (d < 1e-8).all()
    # the file's limits and speeds (the joint-limited UR variants: ±π)
    root = ET.fromstring(text)
    limits = {
        j.get("name"): j.find("limit") for j in root.findall("joint") if j.get("type") == "revolute"
    }
    names = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
    for i, n in enumerate(names):
        lim = limits[n + "_joint"]
        assert lim is not None
        assert robot.lower[i] == float(lim.get("lower", "nan"))
        assert robot.upper[i] == float(lim.get("upper", "nan"))
        assert robot.vmax is not None and robot.vmax[i] == float(lim.get("velocity", "nan"))


def test_ur5_file_matches_the_published_dh() -> None:
    """UR's published UR5 DH (the built-in ur5, standard DH) and the ROS URDF are the
    same arm up to a fixed base rotation and tool frame: the same joint values give
    the same wrist-3 origin after the base rotation about z by π."""
    robot = sixr.Robot.from_urdf(robot_file("ur5_robot.urdf"), "base_link", "tool0")
    ref = sixr.Robot.ur5()
    q = np.random.default_rng(9).uniform(-3, 3, (100, 6))
    Rz = np.diag([-1.0, -1.0, 1.0, 1.0])  # ROS base_link vs UR's base frame
    np.testing.assert_allclose((Rz @ robot.fk(q))[:, :3, 3], ref.fk(q)[:, :3, 3], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "base", "tip", "solver"),
    [("z1.urdf", "link00", "link06", "parallel"), ("kinova.urdf", None, None, "spherical")],
)
def test_other_arms(name: str, base: str | None, tip: str | None, solver: str) -> None:
    path = robot_file(name)
    robot = sixr.Robot.from_urdf(path, base, tip)
    assert robot.solver == solver
    root = ET.fromstring(path.read_text())
    children = {j.find("child").get("link") for j in root.findall("joint")}  # type: ignore[union-attr]
    base = base or next(
        el.get("name") for el in root.findall("link") if el.get("name") not in children
    )
    assert base is not None
    if tip is None:  # the flange: child link of the sixth revolute joint
        tip = [
            j.find("child").get("link")  # type: ignore[union-attr]
            for j in root.findall("joint")
            if j.get("type") in ("revolute", "continuous")
        ][5]
    assert tip is not None
    q = np.random.default_rng(10).uniform(-3, 3, (100, 6))
    assert fk_error(robot, path.read_text(), base, tip, q) <= 1e-12 * robot.scale


def test_kinova_round_off_arm() -> None:
    """The Jaco file is spherical only to round-off (wrist offsets 2e-14 … 5.1e-13 m,
    sin α2 ≈ 2.1e-13): the closed form leaves residuals up to four times that deviation
    unpolished (issue 17). Every slot is still exact (residual ≤ 1e-10·L, and ≤ the
    floor's cap 1e-11·L, re-measured by FK), the generating q comes back (within the
    residual over σ_min), and the solution set equals the general solver's."""
    path = robot_file("kinova.urdf")
    robot = sixr.Robot.from_urdf(path)
    L = robot.scale
    assert robot.solver == "spherical"
    assert 1e-13 < abs(robot.d[4]) < 1e-12  # the round-off is there
    q = np.random.default_rng(12).uniform(-np.pi, np.pi, (2000, 6))
    T = robot.fk(q)
    sol = robot.ik(T)
    assert sol.solver == "spherical"
    # residuals re-measured: FK of every returned slot against its pose
    qs = np.where(sol.valid[..., None], sol.q, 0.0)
    F = robot.fk(qs.reshape(-1, 6)).reshape(*qs.shape[:2], 4, 4)
    dp = np.linalg.norm(F[..., :3, 3] - T[:, None, :3, 3], axis=-1)
    dR = np.linalg.norm(F[..., :3, :3] - T[:, None, :3, :3], axis=(-2, -1))
    assert (np.where(sol.valid, np.maximum(dp, L * dR), 0.0) <= 1e-11 * L).all()
    assert (sol.residual[sol.valid] <= 1e-11 * L).all()
    # the generating q, within an unpolished slot's error: its residual (≤ 2.7e-12·L
    # here) over σ_min of the Jacobian with position rows divided by L
    J = robot.jacobian(q)
    J[:, :3] /= L
    sigma_min = np.linalg.svd(J, compute_uv=False)[:, -1]
    d = np.where(sol.valid, angle_diff(sol.q, q[:, None]).max(-1), np.inf).min(-1)
    assert (d * sigma_min <= 4e-12).all(), np.sort(d * sigma_min)[-5:]
    assert (d < 1e-7).all(), np.sort(d)[-5:]
    # the same solution set as the general eigenvalue solver (independent), both ways
    k = slice(0, 2000, 50)
    gen = robot.ik(T[k], solver="general")
    for i in range(len(gen.count)):
        a, b = sol.q[k][i][sol.valid[k][i]], gen.q[i][gen.valid[i]]
        assert len(a) == len(b), (i, len(a), len(b))
        dist = angle_diff(a[:, None], b[None]).max(-1)
        assert (dist.min(1) < 1e-8).all() and (dist.min(0) < 1e-8).all(), i


# ------------------------------------------------------------------------- errors

ARM = random_chain(np.random.default_rng(11), "general")


def with_joint(i: int, jtype: str, extra: str = "") -> str:
    """ARM with joint ``i`` of another type (and extra XML inside it)."""
    links = [f'<link name="l{k}"/>' for k in range(len(ARM) + 1)]
    js = []
    for k, (t, xyz, rpy, axis) in enumerate(ARM):
        if k == i:
            t = jtype
        js.append(
            joint_xml(f"j{k}", t, f"l{k}", f"l{k + 1}", xyz, rpy, axis, extra if k == i else "")
        )
    return '<robot name="r">' + "".join(links + js) + "</robot>"


def movable_index(n: int) -> int:
    return [k for k, j in enumerate(ARM) if j[0] != "fixed"][n]


@pytest.mark.parametrize(
    ("text", "kwargs", "match"),
    [
        (
            with_joint(movable_index(2), "prismatic"),
            {},
            r"joint 'j\d+' \(prismatic, link 'l\d+' → 'l\d+'\) is prismatic",
        ),
        (with_joint(movable_index(1), "floating"), {}, r"is floating"),
        (
            with_joint(movable_index(3), "revolute", '<mimic joint="j0"/>'),
            {},
            r"joint 'j\d+' \(revolute, link 'l\d+' → 'l\d+'\) mimics joint 'j0'",
        ),
        (
            with_joint(movable_index(5), "fixed"),
            {},
            r"only 5 movable joint\(s\) below base_link='l0'",
        ),
        (
            with_joint(movable_index(5), "fixed"),
            {"tip_link": f"l{len(ARM)}"},
            r"has 5 revolute joints \('j",
        ),
        (
            with_joint(len(ARM) - 1, "revolute"),
            {},
            r"more than six movable joints below base_link='l0' \('j\d+' after the sixth\)",
        ),
        (
            with_joint(len(ARM) - 1, "revolute"),
            {"tip_link": f"l{len(ARM)}"},
            r"has 7 revolute joints",
        ),
        (
            chain_xml(ARM),
            {"base_link": "l3", "tip_link": "l1"},
            r"tip_link='l1' is not below base_link='l3'",
        ),
        (
            chain_xml(ARM),
            {"base_link": "nope"},
            r"base_link='nope' is not a link of the file \(links: 'l0'",
        ),
        (chain_xml(ARM), {"tip_link": "nope"}, r"tip_link='nope' is not a link"),
        ("<robot name='x'><link name='a'/>", {}, r"not well-formed XML"),
        ("<sdf/>", {}, r"root element is <sdf>, expected <robot>"),
        (
            "<robot xmlns:xacro='http://wiki.ros.org/xacro'/>",
            {},
            r"no <link> elements \(a xacro file",
        ),
        (
            chain_xml(ARM).replace('rpy="', 'rpy="1 2 ', 1),
            {},
            r"joint 'j0': rpy='1 2 .*': expected three finite numbers",
        ),
        (
            chain_xml(ARM).replace('<parent link="l0"/>', '<parent link="ghost"/>'),
            {},
            r"joint 'j0' \(.*\): link 'ghost' is not defined by a <link>",
        ),
        (
            chain_xml(ARM).replace('<limit lower="-3.0"', '<limit lower="3.0"', 1),
            {},
            r"<limit lower=3.0 upper=2.5>: lower > upper",
        ),
        (
            chain_xml(ARM).replace(
                '<limit lower="-3.0" upper="2.5" velocity="2.0" effort="10"/>', "", 1
            ),
            {},
            r"is revolute but has no <limit>",
        ),
        (
            chain_xml(ARM).replace('type="revolute"', 'type="hinge"', 1),
            {},
            r"type='hinge': expected one of",
        ),
    ],
)
def test_errors_name_the_joint_and_link(text: str, kwargs: dict[str, str], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        sixr.Robot.from_urdf(text, **kwargs)


def test_branching_tree_needs_a_tip() -> None:
    text = chain_xml(ARM).replace(
        "</robot>",
        '<link name="side"/><joint name="s" type="continuous"><parent link="l1"/>'
        '<child link="side"/><axis xyz="0 0 1"/></joint></robot>',
    )
    with pytest.raises(ValueError, match=r"the tree branches at link 'l1' .*pass tip_link"):
        sixr.Robot.from_urdf(text)
    assert sixr.Robot.from_urdf(text, tip_link=f"l{len(ARM)}").solver == "general"


def test_missing_file_is_an_os_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        sixr.Robot.from_urdf(tmp_path / "none.urdf")


def test_entity_declarations_are_refused_with_the_urdf_extra() -> None:
    """The "urdf" extra (defusedxml, in the test extra too) refuses entity
    declarations, the vector of XML bombs."""
    bomb = (
        '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
        '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]><robot name="&b;"><link name="x"/></robot>'
    )
    with pytest.raises(
        ValueError, match=r"URDF document: refused by defusedxml: EntitiesForbidden"
    ):
        sixr.Robot.from_urdf(bomb)
