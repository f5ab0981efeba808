"""Where a mobile painting robot should stand: the basepos planner from Python.

Keyword options are the CLI's (``basepos plan --help``), with ``_`` for ``-``:
``grid=(5, 5, 5)`` is ``--grid 5,5,5``, ``no_map=True`` is ``--no-map``, ``part=[a, b]`` is
``--part a --part b``. Answers are the dicts of ``--format json`` (docs/json.md). Bad input
raises ``ValueError`` (``OSError`` when a file cannot be read) with the CLI's message; notes
are ``UserWarning``s. See docs/python.md.
"""

import os
from typing import Any, Optional, Tuple, Union, final

import numpy as np
import numpy.typing as npt

from . import study as study

__all__ = ["__version__", "Path", "Robot", "booth", "check", "cover", "plan", "read_path", "score_bases", "study"]
__version__: str

_ArrayLike = npt.ArrayLike
_PathLike = Union[str, "os.PathLike[str]"]

@final
class Robot:
    """A robot: the bundled IRB 5500 (``path=None``), a robot file (TOML) or a URDF with its
    ``overlay`` file (TOML) and ``flange_link``."""

    def __new__(
        cls,
        path: Optional[_PathLike] = None,
        overlay: Optional[_PathLike] = None,
        flange_link: Optional[str] = None,
    ) -> "Robot": ...
    @property
    def path(self) -> Optional[str]:
        """The robot file it was read from (None for the bundled IRB 5500)."""
    def fk(self, q_deg: _ArrayLike, flange: bool = False) -> npt.NDArray[np.float64]:
        """The TCP pose (the flange's with ``flange=True``) in F1 for six joint values in
        degrees: a 4x4 array, mm."""
    def ik(self, pose: _ArrayLike, flange: bool = False) -> npt.NDArray[np.float64]:
        """Every IK branch within the joint limits for a 4x4 TCP pose (flange pose with
        ``flange=True``) in F1, mm: an (n, 6) array of joint values, degrees."""

@final
class Path:
    """A path segment or target set: surface points in the cell frame F0, mm."""

    @staticmethod
    def from_arrays(
        points: _ArrayLike,
        normals: Optional[_ArrayLike] = None,
        axes: Optional[_ArrayLike] = None,
        strokes: Optional[_ArrayLike] = None,
        units: str = "mm",
    ) -> "Path":
        """A path from (n, 3) positions and (n, 3) outward normals (or (n, 6) x,y,z,nx,ny,nz
        rows), optional (n, 3) spray-ellipse axes and (n,) integer stroke labels, in ``"mm"``
        or ``"m"``; the CSV path format's rules, errors naming the 0-based row."""
    @property
    def points(self) -> npt.NDArray[np.float64]:
        """Positions in F0, (n, 3), mm."""
    @property
    def normals(self) -> npt.NDArray[np.float64]:
        """Outward surface normals, (n, 3)."""
    @property
    def axes(self) -> npt.NDArray[np.float64]:
        """Spray-ellipse long axes, (n, 3)."""
    @property
    def strokes(self) -> list[int]:
        """Each point's stroke, numbered 0, 1, ... in path order."""
    @property
    def name(self) -> str:
        """The file it was read from, or ``<arrays>``."""
    def __len__(self) -> int: ...

def read_path(file: _PathLike, units: Optional[str] = None) -> Path:
    """Reads a CSV path or a PCL .pcd cloud (default units: mm for CSV, m for .pcd)."""

def plan(
    path: Union[Path, _PathLike], *, joints: bool = False, **options: Any
) -> Union[dict[str, Any], Tuple[dict[str, Any], Optional[npt.NDArray[np.float64]]]]:
    """The best base, as ``basepos plan --format json``; with ``joints=True`` a pair
    (answer, the best track as an (n, 6) array in degrees, or None); ``rapid="FILE.mod"``
    writes the planned base's RAPID module."""

def check(path: Union[Path, _PathLike], **options: Any) -> dict[str, Any]:
    """Whether the segment fits one base and how to cut it, as ``basepos check --format
    json``."""

def cover(path: Union[Path, _PathLike], **options: Any) -> dict[str, Any]:
    """The fewest stations, as ``basepos cover --format json``; ``out_dir="DIR"`` writes each
    station's files there, as ``cover --out-dir`` does."""

def booth(file: _PathLike, **options: Any) -> dict[str, Any]:
    """Several robots on one part, as ``basepos booth FILE --format json``; ``out_dir="DIR"``
    (with the ``rapid_*`` options) writes each robot's RAPID module there."""

def score_bases(
    path: Union[Path, _PathLike], bases: _ArrayLike, **options: Any
) -> dict[str, Any]:
    """Scores each base of an (m, 3) array of F0 positions in mm, or (m, 4) with a yaw in
    degrees, as ``plan --base`` does, in parallel; ``yaw="face"`` (or one angle) turns (m, 3)
    bases by that rule. Returns ``feasible`` (m,) bool, ``pose``
    (m,) int (the failing pose, -1 if none), ``reason`` (list of m str, "" when feasible) and
    ``xi`` (m, 3) raw criteria (NaN when infeasible)."""
