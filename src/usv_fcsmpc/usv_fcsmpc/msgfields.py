"""
Field dictionaries of what the FCS-MPC publishes, ``cas/status`` (usv_msgs/CasStatus) and
``cas/predicted_path`` (nav_msgs/Path), and parsing of what it consumes (``obstacles``, ``goal``).

Pure (no rclpy). The core is NED (x north, y east, clockwise); the messages are ENU (REP-103).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from usv_model.frames import psi_to_yaw
from usv_model.msgfields import header_fields, stamp_fields

from .obstacles import CircleObstacle, PolygonObstacle

MODE_NORMAL = 0
MODE_EMERGENCY = 1
MODE_STALE_INPUT = 2
_MODE_NAMES = {"NORMAL": MODE_NORMAL, "EMERGENCY": MODE_EMERGENCY, "STALE_INPUT": MODE_STALE_INPUT,
               "STALE": MODE_STALE_INPUT}
#: Sub-score names in the order of eq. (17)-(22) and their CasStatus fields.
SCORE_FIELDS = ("attainability", "safety", "compliance", "stability", "rapidity")


def mode_code(mode: Any) -> int:
    """CasStatus MODE_* of a controller mode (enum, name or number)."""
    if isinstance(mode, str):
        return _MODE_NAMES.get(mode.upper(), MODE_EMERGENCY)
    name = getattr(mode, "name", None)
    if isinstance(name, str) and name.upper() in _MODE_NAMES:
        return _MODE_NAMES[name.upper()]
    try:
        return int(mode)
    except (TypeError, ValueError):
        return MODE_EMERGENCY


def _floats(value: Any) -> list[float]:
    return [] if value is None else [float(v) for v in np.asarray(value, dtype=float).ravel()]


def cas_status_fields(decision: Any, t: float, state_t: float) -> dict[str, Any]:
    """
    ``usv_msgs/CasStatus`` of a usv_fcsmpc ``Decision`` made at ``t`` for the state stamped ``state_t``.

    Every candidate of eq. (16) with its five sub-scores (eq. 17-22), the quality (eq. 24) and whether the
    stop-distance test (eq. 19) eliminated it.
    """
    delta = _floats(getattr(decision, "candidate_delta", None))
    fields: dict[str, Any] = {
        "header": header_fields(t),
        "state_stamp": stamp_fields(state_t),
        "mode": mode_code(getattr(decision, "mode", MODE_NORMAL)),
        "reason": str(getattr(decision, "reason", "") or ""),
        "candidates": len(delta),
        "chosen": int(getattr(decision, "chosen", -1)),
        "delta_cmd_rad": delta,
        "n_cmd_rps": _floats(getattr(decision, "candidate_n", None)),
        "compute_time_ms": 1000.0 * float(getattr(decision, "compute_time_s", 0.0) or 0.0),
    }
    for name in (*SCORE_FIELDS, "quality"):
        fields[name] = _floats(getattr(decision, name, None))
    eliminated = getattr(decision, "eliminated", None)
    fields["eliminated"] = [] if eliminated is None else [bool(v) for v in np.asarray(eliminated).ravel()]
    return fields


def safe_status_fields(t: float, state_t: float, reason: str) -> dict[str, Any]:
    """CasStatus of the safe command (n -> 0, delta -> 0) because of stale or missing input."""
    return {"header": header_fields(t), "state_stamp": stamp_fields(state_t), "mode": MODE_STALE_INPUT,
            "reason": reason, "candidates": 0, "chosen": -1, "compute_time_ms": 0.0}


def path_fields(predicted_path: Any, t: float, step_s: float) -> dict[str, Any]:
    """``nav_msgs/Path`` (frame map, ENU) of a predicted NED path of shape (steps + 1, 2 or more)."""
    pts = np.asarray(predicted_path if predicted_path is not None else np.zeros((0, 2)), dtype=float)
    if pts.ndim != 2 or pts.shape[0] == 0:
        return {"header": header_fields(t), "poses": []}
    poses = []
    for k, p in enumerate(pts):
        if k + 1 < len(pts):
            psi = math.atan2(pts[k + 1, 1] - p[1], pts[k + 1, 0] - p[0])
        elif k:
            psi = math.atan2(p[1] - pts[k - 1, 1], p[0] - pts[k - 1, 0])
        else:
            psi = 0.0
        yaw = psi_to_yaw(psi if pts.shape[1] < 3 else float(p[2]))
        poses.append({"header": header_fields(t + k * step_s),
                      "pose": {"position": {"x": float(p[1]), "y": float(p[0]), "z": 0.0},
                               "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(0.5 * yaw),
                                               "w": math.cos(0.5 * yaw)}}})
    return {"header": header_fields(t), "poses": poses}


#: Obstacle.msg TYPE_* constants.
TYPE_CIRCLE = 0
TYPE_POLYGON = 1
#: Coordinates beyond this are not of a harbour or a coast we sail [m].
MAX_COORDINATE_M = 1.0e7


def obstacle_array_problems(msg: Any) -> list[str]:
    """Reasons an ``usv_msgs/ObstacleArray`` cannot be used (non-finite, out of range); empty when fine."""
    problems = []
    for o in msg.obstacles:
        if o.type == TYPE_CIRCLE:
            values = [o.center_x_m, o.center_y_m, o.radius_m]
            if not all(math.isfinite(v) for v in values):
                problems.append(f"obstacle {o.id!r}: not finite")
            elif o.radius_m <= 0.0 or max(abs(o.center_x_m), abs(o.center_y_m)) > MAX_COORDINATE_M:
                problems.append(f"obstacle {o.id!r}: radius {o.radius_m} or centre out of range")
        elif o.type == TYPE_POLYGON:
            xs, ys = [float(v) for v in o.polygon_x_m], [float(v) for v in o.polygon_y_m]
            if len(xs) != len(ys) or len(xs) < 3:
                problems.append(f"obstacle {o.id!r}: polygon needs >= 3 vertices with x and y")
            elif not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE_M for v in xs + ys):
                problems.append(f"obstacle {o.id!r}: polygon vertex not finite or out of range")
        else:
            problems.append(f"obstacle {o.id!r}: unknown type {o.type}")
    return problems


def obstacles_from_array(msg: Any) -> list[CircleObstacle | PolygonObstacle]:
    """Core obstacles (NED) of an ObstacleArray (ENU); raises ObstacleError on bad geometry."""
    out: list[CircleObstacle | PolygonObstacle] = []
    for o in msg.obstacles:
        if o.type == TYPE_CIRCLE:
            out.append(CircleObstacle(float(o.center_y_m), float(o.center_x_m), float(o.radius_m), str(o.id)))
        else:
            pts = np.column_stack([np.asarray(o.polygon_y_m, dtype=float),
                                   np.asarray(o.polygon_x_m, dtype=float)])
            out.append(PolygonObstacle(pts, str(o.id)))
    return out


def goal_problems(msg: Any) -> list[str]:
    """Reasons a goal ``geometry_msgs/PointStamped`` cannot be used; empty when fine."""
    x, y = msg.point.x, msg.point.y
    if not (math.isfinite(x) and math.isfinite(y)):
        return [f"goal ({x}, {y}) is not finite"]
    if max(abs(x), abs(y)) > MAX_COORDINATE_M:
        return [f"goal ({x}, {y}) out of range"]
    return []
