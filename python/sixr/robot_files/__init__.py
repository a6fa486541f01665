"""Robot models from files: URDF (:mod:`.urdf`, converted to an exact modified-DH table
by :mod:`.dh_from_axes`) and sixr's own JSON/TOML documents (:mod:`.document`).

The public entry points are methods of :class:`sixr.Robot`: ``from_urdf``,
``from_dict``, ``to_dict``, ``load`` and ``save``; :func:`load` here is what
``Robot.load`` and the CLI's ``--robot`` call.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from .document import FILE_SUFFIXES, RobotFileError, read
from .urdf import UrdfError

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["FILE_SUFFIXES", "RobotFileError", "UrdfError", "load"]


def load(
    source: str | os.PathLike[str], base_link: str | None = None, tip_link: str | None = None
) -> Robot:
    """A built-in model by name, or a robot from a ``.json``, ``.toml`` or ``.urdf`` file."""
    from ..robot import BUILTIN_MODELS, Robot

    if isinstance(source, str) and source in BUILTIN_MODELS:
        if base_link is not None or tip_link is not None:
            raise RobotFileError(f"{source}: base_link and tip_link apply to URDF files only")
        return Robot.builtin(source)
    path = os.fspath(source)
    if not path.lower().endswith(FILE_SUFFIXES):
        raise RobotFileError(
            f"robot: expected a built-in model ({', '.join(BUILTIN_MODELS)}) or a file "
            f"ending in {', '.join(FILE_SUFFIXES)}, got {path!r}"
        )
    return read(path, base_link, tip_link)
