"""
Field dictionaries of ``usv_msgs/TargetTrack(Array)`` (topics ``ais/reports`` and ``targets``) and their
parsing back into the tracker core's types.

Pure (no rclpy). Topics are ENU (x east, y north, course counter-clockwise from east); the core is NED
(x north, y east, course clockwise from north).
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from usv_colregs.types import VesselState
from usv_model.frames import psi_to_yaw, yaw_to_psi
from usv_model.msgfields import header_fields, stamp_seconds

from .tracker import ReportSource, TargetReport, Track

#: Plausibility limits of a report: no vessel we meet moves faster or is larger than this.
MAX_TARGET_SPEED_MPS = 60.0
MAX_TARGET_RADIUS_M = 500.0
MAX_COORDINATE_M = 1.0e7


def target_track_fields(state: VesselState, stamp_s: float, source: int = ReportSource.SIM) -> dict[str, Any]:
    """``usv_msgs/TargetTrack`` fields of a target's NED state at ``stamp_s`` [s]."""
    return {
        "header": header_fields(stamp_s),
        "id": state.id,
        "source": int(source),
        "x_m": float(state.y),
        "y_m": float(state.x),
        "course_rad": psi_to_yaw(float(state.course)),
        "speed_mps": float(state.speed),
        "radius_m": float(state.radius),
    }


def report_array_fields(reports: Iterable[TargetReport], t: float) -> dict[str, Any]:
    """``usv_msgs/TargetTrackArray`` of raw reports published at ``t`` [s] (topic ``ais/reports``)."""
    return {"header": header_fields(t),
            "tracks": [target_track_fields(r.state, r.stamp_s, r.source) for r in reports]}


def track_array_fields(tracks: Iterable[Track], t: float) -> dict[str, Any]:
    """``usv_msgs/TargetTrackArray`` of tracks dead-reckoned to the control instant ``t`` (``targets``)."""
    return {"header": header_fields(t),
            "tracks": [target_track_fields(tr.state, tr.stamp_s, tr.source) for tr in tracks]}


def target_track_problems(msg: Any) -> list[str]:
    """Reasons one TargetTrack cannot be used (non-finite, out of range); empty when fine."""
    problems = []
    for name in ("x_m", "y_m", "course_rad", "speed_mps", "radius_m"):
        value = getattr(msg, name)
        if not math.isfinite(value):
            problems.append(f"target {msg.id!r}: {name} is not finite ({value})")
    if problems:
        return problems
    if abs(msg.x_m) > MAX_COORDINATE_M or abs(msg.y_m) > MAX_COORDINATE_M:
        problems.append(f"target {msg.id!r}: position ({msg.x_m}, {msg.y_m}) out of range")
    if not 0.0 <= msg.speed_mps <= MAX_TARGET_SPEED_MPS:
        problems.append(f"target {msg.id!r}: speed {msg.speed_mps} m/s outside [0, {MAX_TARGET_SPEED_MPS}]")
    if not 0.0 <= msg.radius_m <= MAX_TARGET_RADIUS_M:
        problems.append(f"target {msg.id!r}: radius {msg.radius_m} m outside [0, {MAX_TARGET_RADIUS_M}]")
    if not msg.id:
        problems.append("target without id")
    return problems


def track_array_problems(msg: Any) -> list[str]:
    """Reasons a TargetTrackArray cannot be used: the problems of each of its tracks."""
    problems = []
    for track in msg.tracks:
        problems += target_track_problems(track)
    return problems


def vessel_state_from_track(msg: Any) -> VesselState:
    """NED :class:`VesselState` of a TargetTrack message."""
    return VesselState(float(msg.y_m), float(msg.x_m), yaw_to_psi(float(msg.course_rad)),
                       float(msg.speed_mps), float(msg.radius_m), str(msg.id))


def report_from_track(msg: Any) -> TargetReport:
    """Tracker-core :class:`TargetReport` of a TargetTrack message (stamp = its header stamp)."""
    source = ReportSource(msg.source) if msg.source in iter(ReportSource) else ReportSource.SIM
    return TargetReport(vessel_state_from_track(msg), stamp_seconds(msg.header.stamp), source)


def vessel_states_from_array(msg: Any) -> list[VesselState]:
    """The NED states of every track of a TargetTrackArray."""
    return [vessel_state_from_track(track) for track in msg.tracks]
