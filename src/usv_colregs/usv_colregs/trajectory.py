"""
Reading recorded runs for the evaluator: ``trajectory.csv`` of a run directory (DESIGN.md, "Run outputs").

File frame: ENU positions ``east_m``, ``north_m`` [m], courses ``course_deg`` clockwise from north [deg],
speeds ``speed_mps`` [m/s], one row per vessel every 0.1 s. In memory: NED (x north, y east) and
radians, as the rest of the core. Recorded courses are angles of a continuous motion, so any finite value
is accepted and wrapped to [0, 2 pi) (unambiguous); NaN/inf, negative speeds, missing columns, unparsable
numbers and times going backwards are errors naming the file, the line and the column.
"""
from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import TrajectoryError

REQUIRED_COLUMNS = ("t_s", "vessel", "east_m", "north_m", "course_deg", "speed_mps")


@dataclass(frozen=True)
class VesselTrack:
    """
    One vessel's recorded motion; arrays of equal length, time ascending.

    Attributes
    ----------
    id : str
    t : ndarray
        Time [s].
    x, y : ndarray
        North and east position [m] (NED).
    course : ndarray
        Course over ground clockwise from north, [0, 2 pi) [rad].
    speed : ndarray
        Speed over ground [m/s].
    """

    id: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    course: np.ndarray
    speed: np.ndarray


@dataclass(frozen=True)
class Trajectory:
    """
    Tracks of every vessel of a run, in the order the file first lists them; ``source`` names the file,
    ``radii`` holds radii [m] the source knows (a bag has them, trajectory.csv has not).
    """

    tracks: dict[str, VesselTrack]
    source: str = "<memory>"
    radii: dict[str, float] = field(default_factory=dict)

    @property
    def vessel_ids(self) -> list[str]:
        return list(self.tracks)

    @classmethod
    def from_arrays(cls, tracks: Mapping[str, Mapping[str, np.ndarray]],
                    source: str = "<memory>") -> Trajectory:
        """
        Build from ``{id: {"t", "x", "y", "course", "speed"}}`` (NED, radians); checked like a file.
        """
        out: dict[str, VesselTrack] = {}
        for vid, cols in tracks.items():
            arrays = {}
            for key in ("t", "x", "y", "course", "speed"):
                if key not in cols:
                    raise TrajectoryError(f"{source}: vessel {vid!r} has no {key!r} array")
                a = np.asarray(cols[key], dtype=float)
                if a.ndim != 1 or not np.isfinite(a).all():
                    raise TrajectoryError(f"{source}: vessel {vid!r} {key}: must be a finite 1-D array")
                arrays[key] = a
            n = {a.shape[0] for a in arrays.values()}
            if len(n) != 1:
                raise TrajectoryError(f"{source}: vessel {vid!r}: arrays of different lengths")
            if (arrays["speed"] < 0.0).any():
                raise TrajectoryError(f"{source}: vessel {vid!r}: negative speed")
            if (np.diff(arrays["t"]) <= 0.0).any():
                raise TrajectoryError(f"{source}: vessel {vid!r}: times not strictly increasing")
            out[str(vid)] = VesselTrack(str(vid), arrays["t"], arrays["x"], arrays["y"],
                                        np.mod(arrays["course"], 2 * math.pi), arrays["speed"])
        if not out:
            raise TrajectoryError(f"{source}: no vessels")
        return cls(out, source)


def _float(text: str, path: Path, line: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise TrajectoryError(f"{path}:{line}: column {column}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise TrajectoryError(f"{path}:{line}: column {column}: {text!r} is not finite")
    return value


def resolve_trajectory_path(path: str | Path) -> Path:
    """``path`` itself if it is a file, ``path/trajectory.csv`` for a run directory."""
    p = Path(path)
    if p.is_dir():
        p = p / "trajectory.csv"
        if not p.is_file():
            raise TrajectoryError(f"{path}: run directory has no trajectory.csv")
    elif not p.is_file():
        raise TrajectoryError(f"{path}: no such file or run directory")
    return p


def read_trajectory(path: str | Path) -> Trajectory:
    """
    Read ``trajectory.csv`` (or a run directory holding one) into NED tracks.

    Raises
    ------
    TrajectoryError
        Naming the file, line and column of the first problem.
    """
    p = resolve_trajectory_path(path)
    rows: dict[str, list[tuple[float, float, float, float, float]]] = {}
    try:
        with p.open(newline="") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames or []
            missing = [c for c in REQUIRED_COLUMNS if c not in header]
            if missing:
                raise TrajectoryError(f"{p}: missing column(s) {', '.join(missing)} "
                                      f"(header: {','.join(header)})")
            for row in reader:
                line = reader.line_num
                vid = (row["vessel"] or "").strip()
                if not vid:
                    raise TrajectoryError(f"{p}:{line}: column vessel: empty")
                t = _float(row["t_s"], p, line, "t_s")
                east = _float(row["east_m"], p, line, "east_m")
                north = _float(row["north_m"], p, line, "north_m")
                course = _float(row["course_deg"], p, line, "course_deg")
                speed = _float(row["speed_mps"], p, line, "speed_mps")
                if speed < 0.0:
                    raise TrajectoryError(f"{p}:{line}: column speed_mps: negative speed {speed!r}")
                track = rows.setdefault(vid, [])
                if track and t <= track[-1][0]:
                    raise TrajectoryError(f"{p}:{line}: column t_s: time {t!r} of vessel {vid!r} does not "
                                          f"increase (previous {track[-1][0]!r})")
                track.append((t, north, east, math.radians(course) % (2 * math.pi), speed))
    except UnicodeDecodeError as exc:
        raise TrajectoryError(f"{p}: not a text CSV file ({exc})") from exc
    except csv.Error as exc:
        raise TrajectoryError(f"{p}: malformed CSV ({exc})") from exc
    if not rows:
        raise TrajectoryError(f"{p}: no data rows")
    tracks = {}
    for vid, data in rows.items():
        a = np.asarray(data, dtype=float)
        tracks[vid] = VesselTrack(vid, a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4])
    return Trajectory(tracks, str(p))
