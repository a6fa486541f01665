"""Robot files and documents: the :class:`~sixr.Robot` methods that read and write
URDF, JSON and TOML (the work is done in :mod:`sixr.robot_files`)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from .robot import Robot


class RobotFiles:
    """Mixin of :class:`~sixr.Robot`: constructors from files and documents, and writers."""

    __slots__ = ()

    @classmethod
    def from_urdf(
        cls,
        path_or_string: str | os.PathLike[str] | bytes,
        base_link: str | None = None,
        tip_link: str | None = None,
        *,
        parallel_tol: float = 1e-10,
    ) -> Robot:
        """The six revolute joints between two links of a URDF, as an exact DH model.

        Parameters
        ----------
        path_or_string : str, path or bytes
            A ``.urdf`` file, or the XML itself (a string starting with ``<``).
        base_link : str, optional
            The link the arm stands on; default the root link of the file.
        tip_link : str, optional
            The link whose frame is the tool; default the child link of the sixth
            revolute joint below ``base_link`` (the flange). Fixed joints between
            them fold into the base and tool transforms.
        parallel_tol : float
            Consecutive axes less than this (|sin| of the angle) from parallel are
            modelled as parallel (a warning tells when that moves the FK by more
            than 1e-12·L).

        Returns
        -------
        Robot
            Modified DH, metres (``length_unit="m"``), ``q`` = the URDF joint values:
            joint limits from ``<limit lower upper>`` (continuous joints unlimited),
            ``vmax`` from ``velocity`` (inf where absent). FK equals the file's chain.

        Raises
        ------
        ValueError
            (``sixr.robot_files.UrdfError``) naming the joint and links: malformed
            XML, unknown links, a tip not below the base, prismatic, floating, planar
            or mimic joints in the chain, or not exactly six revolute joints.
        """
        from .robot_files.urdf import robot_from_urdf

        return robot_from_urdf(path_or_string, base_link, tip_link, parallel_tol=parallel_tol)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Robot:
        """A robot from a document of the ``sixr-robot`` schema (what :meth:`to_dict`
        returns; the schema is in ``docs/robots.md``). Raises ``ValueError`` naming
        the bad key."""
        from .robot_files.document import from_dict

        return from_dict(d)

    def to_dict(self) -> dict[str, Any]:
        """This robot as a ``sixr-robot`` document of plain Python values (JSON/TOML
        ready): ``from_dict(robot.to_dict())`` rebuilds it bit for bit."""
        from .robot_files.document import to_dict

        return to_dict(cast("Robot", self))

    @classmethod
    def load(
        cls,
        source: str | os.PathLike[str],
        *,
        base_link: str | None = None,
        tip_link: str | None = None,
    ) -> Robot:
        """A built-in model by name, or a robot file: ``.json``, ``.toml`` (see
        :meth:`to_dict`) or ``.urdf`` (see :meth:`from_urdf`, which takes
        ``base_link`` and ``tip_link``)."""
        from .robot_files import load

        return load(source, base_link, tip_link)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write this robot to a ``.json`` or ``.toml`` file (:meth:`load` reads it
        back bit for bit); returns the ``pathlib.Path``."""
        from .robot_files.document import write

        return write(cast("Robot", self), os.fspath(path))
