"""
Field dictionaries of the messages the simulator publishes (and writes to run.mcap), from core objects.

Pure (no rclpy, no message types): a dict becomes an rclpy message in a node
(``usv_model.conversions.to_ros``) or a rosbags message in the in-process loop (``usv_bringup.bags``).
Core objects are NED (x north, y east, courses clockwise from north); messages are ENU / FLU (REP-103).
Target tracks (``ais/reports``, ``targets``) are :mod:`usv_perception.msgfields`'; encounters are
:mod:`usv_colregs.msgfields`'; own-ship state and pod command :mod:`usv_model.msgfields`'.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from usv_model import dynamics as dyn
from usv_model.frames import frd_to_flu, ned_to_enu, psi_to_yaw
from usv_model.msgfields import header_fields, stamp_fields

from .scenario import Goal, ObstacleSpec

#: The simulator's truth is exact: an all-zero 6x6 covariance (fixed-size float64[36] fields).
_ZERO_COVARIANCE = [0.0] * 36

#: Obstacle.msg TYPE_* constants.
OBSTACLE_TYPE_CIRCLE = 0
OBSTACLE_TYPE_POLYGON = 1


def quaternion_fields(yaw: float) -> dict[str, float]:
    """``geometry_msgs/Quaternion`` of a rotation by ``yaw`` [rad] about z (ENU)."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(0.5 * yaw), "w": math.cos(0.5 * yaw)}


def clock_fields(t: float) -> dict[str, Any]:
    """``rosgraph_msgs/Clock`` at ``t`` [s]."""
    return {"clock": stamp_fields(t)}


def odometry_fields(state: np.ndarray, t: float, child_frame_id: str) -> dict[str, Any]:
    """``nav_msgs/Odometry`` of a full model state: pose in ``map`` (ENU), twist in the body frame (FLU)."""
    east, north = ned_to_enu(float(state[dyn.X]), float(state[dyn.Y]))
    u, v, r = frd_to_flu(float(state[dyn.U]), float(state[dyn.V]), float(state[dyn.R]))
    return {
        "header": header_fields(t),
        "child_frame_id": child_frame_id,
        "pose": {"pose": {"position": {"x": east, "y": north, "z": 0.0},
                          "orientation": quaternion_fields(psi_to_yaw(float(state[dyn.PSI])))},
                 "covariance": _ZERO_COVARIANCE},
        "twist": {"twist": {"linear": {"x": u, "y": v, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": r}},
                  "covariance": _ZERO_COVARIANCE},
    }


def obstacle_array_fields(obstacles: Sequence[ObstacleSpec], t: float) -> dict[str, Any]:
    """``usv_msgs/ObstacleArray`` (frame map, ENU) of usv_fcsmpc circles and polygons."""
    items = []
    for ob in obstacles:
        if hasattr(ob, "radius"):
            east, north = ned_to_enu(ob.x, ob.y)
            items.append({"id": ob.id, "type": OBSTACLE_TYPE_CIRCLE, "center_x_m": east, "center_y_m": north,
                          "radius_m": float(ob.radius)})
        else:
            pts = np.asarray(ob.points, dtype=float)
            items.append({"id": ob.id, "type": OBSTACLE_TYPE_POLYGON, "radius_m": 0.0,
                          "polygon_x_m": pts[:, 1].tolist(), "polygon_y_m": pts[:, 0].tolist()})
    return {"header": header_fields(t), "obstacles": items}


def goal_fields(goal: Goal, t: float) -> dict[str, Any]:
    """``geometry_msgs/PointStamped`` of a goal (frame map, ENU)."""
    east, north = ned_to_enu(goal.x, goal.y)
    return {"header": header_fields(t), "point": {"x": east, "y": north, "z": 0.0}}


def cas_status_fields(decision: Any, t: float, state_t: float) -> dict[str, Any]:
    """``usv_msgs/CasStatus`` of a usv_fcsmpc ``Decision`` made at ``t`` for the state stamped ``state_t``."""
    def col(name: str) -> list[float]:
        return np.asarray(getattr(decision, name), dtype=float).tolist()

    return {
        "header": header_fields(t),
        "state_stamp": stamp_fields(state_t),
        "mode": int(decision.mode),
        "reason": str(decision.reason or ""),
        "candidates": int(np.asarray(decision.candidate_delta).shape[0]),
        "chosen": int(decision.chosen),
        "delta_cmd_rad": col("candidate_delta"),
        "n_cmd_rps": col("candidate_n"),
        "eliminated": [bool(v) for v in np.asarray(decision.eliminated).ravel()],
        "attainability": col("attainability"),
        "safety": col("safety"),
        "compliance": col("compliance"),
        "stability": col("stability"),
        "rapidity": col("rapidity"),
        "quality": col("quality"),
        "compute_time_ms": 1000.0 * float(decision.compute_time_s),
    }
