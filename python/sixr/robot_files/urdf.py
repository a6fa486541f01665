"""Robots from URDF files: the chain of six revolute joints between two links.

Parsed with the standard library's XML parser (:mod:`xml.etree.ElementTree`): the
kinematics of a URDF are its ``<joint>`` elements (type, parent, child, ``<origin>``,
``<axis>``, ``<limit>``, ``<mimic>``) and nothing else, which takes a hundred lines
here, names the joint and link in every error, and needs no dependency. Maintained
URDF packages (``yourdfpy``, ``urchin``) parse the whole model — meshes, inertia,
transmissions — through ``lxml`` and ``trimesh``, and would still leave the
conversion to a DH table to us. The parser expands no external entities and expat
(≥ 2.4.1) caps entity expansion; with the ``urdf`` extra (``defusedxml``) installed,
documents that declare entities at all are refused, for files from untrusted sources.

The chain is converted by :func:`~sixr.robot_files.dh_from_axes.dh_from_axes` into an
exact modified-DH table with base and tool transforms; fixed joints fold into their
neighbours; joint values are the file's (``q`` of sixr = the URDF joint positions),
so ``<limit lower upper>`` are the joint limits and ``velocity`` the speed limits.
"""

from __future__ import annotations

import math
import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._validate import FloatArray
from .dh_from_axes import chain_scale, dh_from_axes

try:
    import defusedxml.ElementTree as _safe_xml  # type: ignore[import-untyped, import-not-found, unused-ignore]
except ImportError:  # the "urdf" extra is not installed: the standard library's parser
    _safe_xml = None

if TYPE_CHECKING:
    from ..robot import Robot

#: Joint types of the URDF specification.
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: FK agreement with the file's chain below which no warning is given (times L).
FK_TOLERANCE = 1e-12


@dataclass(frozen=True)
class Joint:
    """One ``<joint>`` element (lengths in metres, angles in radians)."""

    name: str
    type: str
    parent: str
    child: str
    origin: FloatArray  # (4, 4) parent-link-to-joint-frame transform
    axis: FloatArray  # (3,) unit vector in the joint frame
    lower: float
    upper: float
    velocity: float  # inf when not given (or 0)
    mimic: str | None

    def describe(self) -> str:
        return f"joint {self.name!r} ({self.type}, link {self.parent!r} → {self.child!r})"


def rpy_matrix(rpy: FloatArray) -> FloatArray:
    """URDF's fixed-axis roll-pitch-yaw: ``Rz(yaw) · Ry(pitch) · Rx(roll)``, (3, 3)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_rotation(axis: FloatArray, angle: float) -> FloatArray:
    """Rotation by ``angle`` about the unit vector ``axis`` (Rodrigues), (3, 3)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


class UrdfError(ValueError):
    """A URDF that is malformed or whose chain is not six revolute joints."""


class _Source:
    """Where the XML came from, for messages."""

    def __init__(self, label: str) -> None:
        self.label = label

    def error(self, msg: str) -> UrdfError:
        return UrdfError(f"URDF {self.label}: {msg}")


def _numbers(
    src: _Source, owner: str, el: ET.Element | None, attr: str, default: str
) -> FloatArray:
    text = default if el is None else el.get(attr, default)
    try:
        vals = np.array([float(v) for v in text.split()])
    except ValueError:
        raise src.error(f"{owner}: {attr}={text!r} is not three numbers") from None
    if vals.shape != (3,) or not np.isfinite(vals).all():
        raise src.error(f"{owner}: {attr}={text!r}: expected three finite numbers")
    return vals


def _float(src: _Source, owner: str, el: ET.Element, attr: str, default: float) -> float:
    text = el.get(attr)
    if text is None:
        return default
    try:
        return float(text)
    except ValueError:
        raise src.error(f"{owner}: {attr}={text!r} is not a number") from None


def _parse_joint(src: _Source, el: ET.Element) -> Joint:
    name = el.get("name")
    if not name:
        raise src.error("a <joint> has no name attribute")
    jtype = el.get("type", "")
    owner = f"joint {name!r}"
    if jtype not in JOINT_TYPES:
        raise src.error(f"{owner}: type={jtype!r}: expected one of {', '.join(JOINT_TYPES)}")
    links = []
    for tag in ("parent", "child"):
        sub = el.find(tag)
        link = None if sub is None else sub.get("link")
        if not link:
            raise src.error(f"{owner}: missing <{tag} link='...'/>")
        links.append(link)
    origin_el = el.find("origin")
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(_numbers(src, owner, origin_el, "rpy", "0 0 0"))
    T[:3, 3] = _numbers(src, owner, origin_el, "xyz", "0 0 0")
    axis = _numbers(src, owner, el.find("axis"), "xyz", "1 0 0")
    norm = float(np.linalg.norm(axis))
    if jtype in ("revolute", "continuous", "prismatic") and norm == 0.0:
        raise src.error(f"{owner}: <axis xyz='0 0 0'/> has no direction")
    lower, upper, velocity = -math.inf, math.inf, math.inf
    limit = el.find("limit")
    if jtype == "revolute":
        if limit is None:
            raise src.error(
                f"{owner} is revolute but has no <limit> (the URDF specification requires "
                "one; an unlimited joint is type='continuous')"
            )
        lower = _float(src, owner, limit, "lower", 0.0)
        upper = _float(src, owner, limit, "upper", 0.0)
        if not lower <= upper:
            raise src.error(f"{owner}: <limit lower={lower} upper={upper}>: lower > upper")
    if limit is not None:
        v = _float(src, owner, limit, "velocity", math.inf)
        if v < 0 or math.isnan(v):
            raise src.error(f"{owner}: <limit velocity={v}> must be >= 0")
        velocity = v if v > 0 else math.inf
    mimic = el.find("mimic")
    return Joint(
        name=name,
        type=jtype,
        parent=links[0],
        child=links[1],
        origin=T,
        axis=axis / norm if norm > 0 else axis,
        lower=lower,
        upper=upper,
        velocity=velocity,
        mimic=None if mimic is None else mimic.get("joint", "?"),
    )


@dataclass(frozen=True)
class Urdf:
    """The kinematic tree of a URDF file."""

    name: str
    links: tuple[str, ...]
    joints: tuple[Joint, ...]
    source: _Source

    @property
    def parent_joint(self) -> dict[str, Joint]:
        return {j.child: j for j in self.joints}

    def root(self) -> str:
        children = self.parent_joint
        roots = [name for name in self.links if name not in children]
        if len(roots) != 1:
            raise self.source.error(
                f"expected one root link (a tree), found {len(roots)}: {_names(roots)}"
            )
        return roots[0]

    def check_link(self, link: str, what: str) -> None:
        if link not in self.links:
            raise self.source.error(
                f"{what}={link!r} is not a link of the file (links: {_names(self.links)})"
            )

    def path(self, base: str, tip: str) -> list[Joint]:
        """Joints from ``base`` down to ``tip``, in order."""
        up = self.parent_joint
        path: list[Joint] = []
        links = [tip]
        for _ in range(len(self.joints) + 1):
            if links[-1] == base:
                return path[::-1]
            j = up.get(links[-1])
            if j is None:
                break
            path.append(j)
            links.append(j.parent)
        raise self.source.error(
            f"tip_link={tip!r} is not below base_link={base!r} (the links above it: "
            f"{' → '.join(repr(n) for n in links[::-1])})"
        )

    def default_tip(self, base: str) -> str:
        """The child link of the sixth movable joint below ``base`` (the flange of a
        6R arm; :func:`robot_from_urdf` then rejects the chain if a joint on the way
        is not revolute)."""
        below: dict[str, list[Joint]] = {}
        for j in self.joints:
            below.setdefault(j.parent, []).append(j)

        def movable(link: str) -> list[Joint]:
            found, todo = [], [link]
            while todo:
                for j in below.get(todo.pop(), []):
                    if j.type != "fixed":
                        found.append(j)
                    todo.append(j.child)
            return found

        link, count = base, 0
        for _ in range(len(self.joints) + 1):
            branches = [j for j in below.get(link, []) if j.type != "fixed" or movable(j.child)]
            if not branches:
                raise self.source.error(
                    f"only {count} movable joint(s) below base_link={base!r}: "
                    "a 6R arm has six revolute joints"
                )
            if len(branches) > 1:
                to = _names([j.child for j in branches])
                raise self.source.error(
                    f"the tree branches at link {link!r} (to {to}): pass tip_link=... to "
                    "choose the arm's end"
                )
            j = branches[0]
            count += j.type != "fixed"
            link = j.child
            if count == 6:
                more = movable(link)
                if more:
                    raise self.source.error(
                        f"more than six movable joints below base_link={base!r} "
                        f"({_names([m.name for m in more])} after the sixth): "
                        f"pass tip_link=... (e.g. tip_link={link!r})"
                    )
                return link
        raise self.source.error(f"no end of the chain below base_link={base!r}")


def _names(names: list[str] | tuple[str, ...], limit: int = 12) -> str:
    shown = ", ".join(repr(n) for n in names[:limit])
    return shown + (f", … ({len(names)} in all)" if len(names) > limit else "")


def parse(path_or_string: str | os.PathLike[str] | bytes) -> Urdf:
    """Read a URDF file (a path) or document (a string starting with ``<``, or bytes)."""
    if isinstance(path_or_string, bytes):
        src, text = _Source("document"), path_or_string.decode("utf-8")
    elif isinstance(path_or_string, str) and path_or_string.lstrip().startswith("<"):
        src, text = _Source("document"), path_or_string
    else:
        path = Path(path_or_string)
        src, text = _Source(str(path)), path.read_text(encoding="utf-8")
    try:
        root = ET.fromstring(text) if _safe_xml is None else _safe_xml.fromstring(text)
    except ET.ParseError as e:
        raise src.error(f"not well-formed XML ({e})") from None
    except ValueError as e:  # defusedxml's refusals (EntitiesForbidden, ...)
        raise src.error(f"refused by defusedxml: {e!r}") from None
    if root.tag != "robot":
        raise src.error(f"the root element is <{root.tag}>, expected <robot>")
    links = tuple(el.get("name", "") for el in root.findall("link"))
    if not links:
        hint = " (a xacro file? expand it with xacro first)" if "xacro" in text else ""
        raise src.error(f"no <link> elements{hint}")
    if "" in links:
        raise src.error("a <link> has no name attribute")
    joints = tuple(_parse_joint(src, el) for el in root.findall("joint"))
    seen: set[str] = set()
    for j in joints:
        for link in (j.parent, j.child):
            if link not in links:
                raise src.error(f"{j.describe()}: link {link!r} is not defined by a <link>")
        if j.child in seen:
            raise src.error(f"link {j.child!r} is the child of more than one joint")
        seen.add(j.child)
    return Urdf(root.get("name", "urdf"), links, joints, src)


def chain_fk(joints: list[Joint], q: FloatArray) -> FloatArray:
    """FK of a joint chain, composing the file's origins and axis rotations: joint
    values ``q`` (one per non-fixed joint, in order) → base-to-tip transform (4, 4)."""
    T = np.eye(4)
    k = 0
    for j in joints:
        T = T @ j.origin
        if j.type != "fixed":
            R = np.eye(4)
            R[:3, :3] = axis_rotation(j.axis, float(q[k]))
            T = T @ R
            k += 1
    return T


def robot_from_urdf(
    path_or_string: str | os.PathLike[str] | bytes,
    base_link: str | None = None,
    tip_link: str | None = None,
    *,
    parallel_tol: float = 1e-10,
) -> Robot:
    """See :meth:`sixr.Robot.from_urdf`."""
    from ..robot import Robot

    urdf = parse(path_or_string)
    src = urdf.source
    if base_link is None:
        base_link = urdf.root()
    urdf.check_link(base_link, "base_link")
    if tip_link is None:
        tip_link = urdf.default_tip(base_link)
    urdf.check_link(tip_link, "tip_link")
    chain = urdf.path(base_link, tip_link)
    for j in chain:
        if j.type in ("prismatic", "floating", "planar"):
            raise src.error(f"{j.describe()} is {j.type}: sixr models arms of six revolute joints")
        if j.mimic is not None:
            raise src.error(
                f"{j.describe()} mimics joint {j.mimic!r}: a coupled joint is not an "
                "independent joint of a 6R arm"
            )
    revolute = [j for j in chain if j.type != "fixed"]
    if len(revolute) != 6:
        raise src.error(
            f"the chain {base_link!r} → {tip_link!r} has {len(revolute)} revolute joints "
            f"({_names([j.name for j in revolute])}); a 6R arm has six"
        )
    # Axes at the zero configuration: a point and a direction of each, in the base frame.
    frames, T = [], np.eye(4)
    for j in chain:
        T = T @ j.origin
        if j.type != "fixed":
            frames.append((T[:3, 3].copy(), T[:3, :3] @ j.axis))
    tip = chain_fk(chain, np.zeros(6))
    points = np.array([f[0] for f in frames])
    directions = np.array([f[1] for f in frames])
    model = dh_from_axes(points, directions, tip, parallel_tol=parallel_tol)
    velocity = np.array([j.velocity for j in revolute])
    robot = Robot.from_dh(
        model.alpha,
        model.a,
        model.d,
        model.offset,
        convention="modified",
        lower=[j.lower for j in revolute],
        upper=[j.upper for j in revolute],
        vmax=velocity if np.isfinite(velocity).any() else None,
        base=model.base,
        tool=model.tool,
        name=urdf.name,
        length_unit="m",
    )
    _check_fk(robot, chain, revolute, model.snapped, chain_scale(points, tip), src)
    return robot


def _check_fk(
    robot: Robot,
    chain: list[Joint],
    revolute: list[Joint],
    snapped: tuple[tuple[int, float], ...],
    scale: float,
    src: _Source,
) -> None:
    """Compare the model's FK with the file's chain at the zero configuration and at
    random joint values; warn (naming the axes) when they differ by more than
    ``FK_TOLERANCE · L``."""
    rng = np.random.default_rng(0)
    q = np.vstack([np.zeros(6), rng.uniform(-np.pi, np.pi, (32, 6))])
    model = robot.fk(q)
    err = 0.0
    for qi, Ti in zip(q, model, strict=True):
        ref = chain_fk(chain, qi)
        err = max(
            err,
            float(np.abs(ref[:3, 3] - Ti[:3, 3]).max()),
            scale * float(np.abs(ref[:3, :3] - Ti[:3, :3]).max()),
        )
    if err <= FK_TOLERANCE * scale:
        return
    pairs = ", ".join(
        f"{revolute[i].name!r} and {revolute[i + 1].name!r} ({s:.1e} rad from parallel)"
        for i, s in snapped
    )
    why = (
        f"the axes of {pairs} were modelled as parallel (parallel_tol)"
        if pairs
        else "nearly parallel axes make a DH table ill-conditioned"
    )
    warnings.warn(
        f"URDF {src.label}: the DH model's FK differs from the file's chain by up to "
        f"{err:.2g} m (1e-12·L = {FK_TOLERANCE * scale:.2g} m): {why}",
        UserWarning,
        stacklevel=4,
    )
