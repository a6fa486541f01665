"""Robot files: :meth:`Robot.to_dict` / :meth:`Robot.from_dict` and their JSON and TOML
forms (schema ``sixr-robot``, version 1; documented in ``docs/robots.md``).

A document holds what :meth:`Robot.from_dh` takes — the DH table, convention,
offsets, limits, base and tool — plus the name and the length unit::

    format = "sixr-robot"      # optional marker
    version = 1                # schema version (required)
    name = "ur5"
    length_unit = "m"          # optional: one of sixr.robot.LENGTH_UNITS
    angle_unit = "rad"         # optional: "rad" (default) or "deg"
    convention = "modified"    # or "standard"
    base = [[1.0, 0.0, 0.0, 0.0], ...]   # optional 4x4, row-major
    tool = [[...], ...]                  # optional
    [dh]
    alpha = [...]; a = [...]; d = [...]; offset = [...]   # six each; offset optional
    [limits]                   # optional, each entry optional
    lower = [...]; upper = [...]; vmax = [...]; amax = [...]

``angle_unit = "deg"`` applies to alpha, offset, lower, upper (degrees), vmax (°/s)
and amax (°/s²). Infinite limits are ``inf``/``-inf`` in TOML and the strings
``"inf"``/``"-inf"`` in JSON (strict JSON has no infinity). Unknown keys are errors,
so a misspelt key cannot be silently ignored.

:meth:`Robot.to_dict` writes radians and every float with its shortest round-trip
representation, and base/tool as given to :meth:`Robot.from_dh`, so a robot written
and read back is the same robot bit for bit.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..robot import Robot

FORMAT = "sixr-robot"
VERSION = 1
ANGLE_UNITS = ("rad", "deg")
_TOP = ("format", "version", "name", "length_unit", "angle_unit", "convention", "base", "tool")
_DH = ("alpha", "a", "d", "offset")
_LIMITS = ("lower", "upper", "vmax", "amax")


class RobotFileError(ValueError):
    """A robot document (dict, JSON or TOML) that does not follow the schema."""


def to_dict(robot: Robot) -> dict[str, Any]:
    """See :meth:`sixr.Robot.to_dict`."""
    spec = robot.spec()
    doc: dict[str, Any] = {"format": FORMAT, "version": VERSION, "name": spec["name"]}
    if spec["length_unit"] is not None:
        doc["length_unit"] = spec["length_unit"]
    doc["angle_unit"] = "rad"
    doc["convention"] = spec["convention"]
    doc["base"] = [[float(v) for v in row] for row in spec["base"]]
    doc["tool"] = [[float(v) for v in row] for row in spec["tool"]]
    doc["dh"] = {k: [float(v) for v in spec[k]] for k in _DH}
    limits = {k: [float(v) for v in spec[k]] for k in ("lower", "upper")}
    for k in ("vmax", "amax"):
        if spec[k] is not None:
            limits[k] = [float(v) for v in spec[k]]
    doc["limits"] = limits
    return doc


def _where(label: str, key: str) -> str:
    return f"{label}: {key}" if label else key


def _number(v: object, where: str) -> float:
    if isinstance(v, bool):
        raise RobotFileError(f"{where}: expected a number, got {v!r}")
    if isinstance(v, str):
        s = v.strip().lower()
        if s in ("inf", "+inf", "infinity", "+infinity"):
            return math.inf
        if s in ("-inf", "-infinity"):
            return -math.inf
        raise RobotFileError(f"{where}: expected a number (or 'inf'/'-inf'), got {v!r}")
    try:
        return float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RobotFileError(f"{where}: expected a number, got {v!r}") from None


def _six(v: object, where: str) -> list[float]:
    seq = v.tolist() if isinstance(v, np.ndarray) else v
    if not isinstance(seq, list | tuple) or len(seq) != 6:
        raise RobotFileError(f"{where}: expected a list of 6 numbers (one per joint), got {v!r}")
    return [_number(x, f"{where}[{i}]") for i, x in enumerate(seq)]


def _matrix(v: object, where: str) -> list[list[float]]:
    rows = v.tolist() if isinstance(v, np.ndarray) else v
    if (
        not isinstance(rows, list | tuple)
        or len(rows) != 4
        or not all(isinstance(r, list | tuple) and len(r) == 4 for r in rows)
    ):
        raise RobotFileError(f"{where}: expected a 4x4 matrix (4 rows of 4 numbers), got {v!r}")
    return [[_number(x, f"{where}[{i}][{j}]") for j, x in enumerate(r)] for i, r in enumerate(rows)]


def _table(
    doc: Mapping[str, Any], key: str, allowed: tuple[str, ...], label: str
) -> dict[str, Any]:
    t = doc.get(key, {})
    if not isinstance(t, Mapping):
        raise RobotFileError(f"{_where(label, key)}: expected a table of {', '.join(allowed)}")
    unknown = sorted(set(t) - set(allowed))
    if unknown:
        raise RobotFileError(
            f"{_where(label, key)}: unknown key(s) {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(allowed)}"
        )
    return dict(t)


def from_dict(doc: Mapping[str, Any], label: str = "") -> Robot:
    """See :meth:`sixr.Robot.from_dict`; ``label`` prefixes messages (e.g. the file)."""
    from ..robot import Robot

    if not isinstance(doc, Mapping):
        raise RobotFileError(f"{label or 'robot'}: expected a mapping, got {type(doc).__name__}")
    unknown = sorted(set(doc) - set(_TOP) - {"dh", "limits"})
    if unknown:
        raise RobotFileError(
            f"{label or 'robot'}: unknown key(s) {', '.join(map(repr, unknown))}; allowed: "
            f"{', '.join((*_TOP, 'dh', 'limits'))}"
        )
    if doc.get("format", FORMAT) != FORMAT:
        raise RobotFileError(
            f"{_where(label, 'format')}: expected {FORMAT!r}, got {doc['format']!r}"
        )
    version = doc.get("version")
    if version != VERSION or isinstance(version, bool):
        raise RobotFileError(
            f"{_where(label, 'version')}: this sixr reads schema version {VERSION}, got {version!r}"
        )
    angle_unit = doc.get("angle_unit", "rad")
    if angle_unit not in ANGLE_UNITS:
        raise RobotFileError(
            f"{_where(label, 'angle_unit')}: expected 'rad' or 'deg', got {angle_unit!r}"
        )
    to_rad = math.radians if angle_unit == "deg" else float
    dh = _table(doc, "dh", _DH, label)
    missing = [k for k in ("alpha", "a", "d") if k not in dh]
    if missing:
        raise RobotFileError(f"{_where(label, 'dh')}: missing {', '.join(missing)}")
    limits = _table(doc, "limits", _LIMITS, label)

    def six(table: dict[str, Any], key: str, prefix: str, angle: bool) -> list[float] | None:
        if key not in table:
            return None
        vals = _six(table[key], _where(label, f"{prefix}.{key}"))
        return [to_rad(v) for v in vals] if angle else vals

    kwargs: dict[str, Any] = {
        "alpha": six(dh, "alpha", "dh", True),
        "a": six(dh, "a", "dh", False),
        "d": six(dh, "d", "dh", False),
        "offset": six(dh, "offset", "dh", True),
        "lower": six(limits, "lower", "limits", True),
        "upper": six(limits, "upper", "limits", True),
        "vmax": six(limits, "vmax", "limits", True),
        "amax": six(limits, "amax", "limits", True),
    }
    for key in ("base", "tool"):
        if key in doc:
            kwargs[key] = _matrix(doc[key], _where(label, key))
    for key in ("name", "length_unit", "convention"):
        if key in doc:
            if not isinstance(doc[key], str):
                raise RobotFileError(f"{_where(label, key)}: expected a string, got {doc[key]!r}")
            kwargs[key] = doc[key]
    try:
        return Robot.from_dh(**kwargs)
    except ValueError as e:
        raise RobotFileError(f"{label or 'robot'}: {e}") from e


# ---------------------------------------------------------------------- JSON, TOML
def _json_safe(v: Any) -> Any:
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_json_safe(x) for x in v]
    return v


def _json_lines(v: Any, indent: str) -> str:
    if isinstance(v, Mapping):
        inner = indent + "  "
        items = [f"{inner}{json.dumps(k)}: {_json_lines(x, inner)}" for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(v, list) and v and all(isinstance(x, list) for x in v):
        inner = indent + "  "
        rows = [inner + json.dumps(r, allow_nan=False) for r in v]
        return "[\n" + ",\n".join(rows) + "\n" + indent + "]"
    return json.dumps(v, allow_nan=False, ensure_ascii=False)


def dumps_json(doc: Mapping[str, Any]) -> str:
    """A document as strict JSON (infinities as the strings ``"inf"``/``"-inf"``), one
    line per list of numbers."""
    return _json_lines(_json_safe(dict(doc)), "") + "\n"


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            raise RobotFileError("robot files hold no NaN")
        return repr(v)  # shortest round trip; 'inf'/'-inf' are TOML too
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise RobotFileError(f"cannot write {type(v).__name__} to TOML")


def dumps_toml(doc: Mapping[str, Any]) -> str:
    """A document as TOML (flat keys first, then the ``[dh]`` and ``[limits]`` tables)."""
    lines = []
    for k, v in doc.items():
        if not isinstance(v, Mapping):
            if k in ("base", "tool"):
                rows = ",\n".join("  " + _toml_value(r) for r in v)
                lines.append(f"{k} = [\n{rows},\n]")
            else:
                lines.append(f"{k} = {_toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, Mapping):
            lines.append(f"\n[{k}]")
            lines.extend(f"{kk} = {_toml_value(vv)}" for kk, vv in v.items())
    return "\n".join(lines) + "\n"


def _toml_module() -> Any:
    if sys.version_info >= (3, 11):
        import tomllib

        return tomllib
    try:
        import tomli  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        raise RobotFileError(
            "reading TOML on Python 3.10 needs the 'tomli' package: pip install tomli"
        ) from None
    return tomli


def loads_toml(text: str, label: str = "TOML") -> dict[str, Any]:
    """Parse a TOML document."""
    toml = _toml_module()
    try:
        out: dict[str, Any] = toml.loads(text)
    except toml.TOMLDecodeError as e:
        raise RobotFileError(f"{label}: not valid TOML ({e})") from None
    return out


def loads_json(text: str, label: str = "JSON") -> Any:
    """Parse a JSON document."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise RobotFileError(f"{label}: not valid JSON ({e})") from None


FILE_SUFFIXES = (".json", ".toml", ".urdf")


def read(path: str | Path, base_link: str | None = None, tip_link: str | None = None) -> Robot:
    """A robot from a ``.json``, ``.toml`` or ``.urdf`` file."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FILE_SUFFIXES:
        raise RobotFileError(
            f"{p}: expected a robot file ending in {', '.join(FILE_SUFFIXES)}, got {suffix!r}"
        )
    if suffix == ".urdf":
        from .urdf import robot_from_urdf

        return robot_from_urdf(p, base_link, tip_link)
    if base_link is not None or tip_link is not None:
        raise RobotFileError(f"{p}: base_link and tip_link apply to URDF files only")
    text = p.read_text(encoding="utf-8")
    doc = loads_json(text, str(p)) if suffix == ".json" else loads_toml(text, str(p))
    return from_dict(doc, str(p))


def write(robot: Robot, path: str | Path) -> Path:
    """Write ``robot`` to a ``.json`` or ``.toml`` file; returns the path."""
    p = Path(path)
    suffix = p.suffix.lower()
    doc = to_dict(robot)
    if suffix == ".json":
        p.write_text(dumps_json(doc), encoding="utf-8")
    elif suffix == ".toml":
        p.write_text(dumps_toml(doc), encoding="utf-8")
    else:
        raise RobotFileError(f"{p}: robots are written to .json or .toml files, got {suffix!r}")
    return p
