"""
Field dictionaries of ``usv_msgs/OwnShipState`` and ``usv_msgs/PodCommand`` from the model's state.

Pure (no rclpy, no message types): a dict here is turned into an rclpy message by
``usv_model.conversions.to_ros`` in nodes, and into a rosbags message by ``usv_bringup.bags.build`` when
the in-process loop writes a bag; parsing works on either kind of message object (attribute access).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import dynamics as dyn
from .frames import flu_to_frd, frd_to_flu, ned_to_enu, psi_to_yaw, yaw_to_psi

MAP_FRAME = "map"
_NS = 1_000_000_000


def stamp_fields(t: float) -> dict[str, int]:
    """``builtin_interfaces/Time`` fields of a time ``t`` [s] >= 0 (rounded to the nanosecond)."""
    ns = round(t * _NS)
    return {"sec": ns // _NS, "nanosec": ns % _NS}


def stamp_seconds(stamp: Any) -> float:
    """Seconds of a ``builtin_interfaces/Time`` object or dict."""
    sec = stamp["sec"] if isinstance(stamp, dict) else stamp.sec
    nsec = stamp["nanosec"] if isinstance(stamp, dict) else stamp.nanosec
    return sec + nsec * 1e-9


def stamp_nanoseconds(stamp: Any) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time`` object or dict."""
    sec = stamp["sec"] if isinstance(stamp, dict) else stamp.sec
    nsec = stamp["nanosec"] if isinstance(stamp, dict) else stamp.nanosec
    return int(sec) * _NS + int(nsec)


def header_fields(t: float, frame_id: str = MAP_FRAME) -> dict[str, Any]:
    """``std_msgs/Header`` fields."""
    return {"stamp": stamp_fields(t), "frame_id": frame_id}


def own_ship_state_fields(state: np.ndarray, t: float, vessel_id: str, radius_m: float) -> dict[str, Any]:
    """``usv_msgs/OwnShipState`` fields of a full model state (NED, see usv_model.dynamics)."""
    east, north = ned_to_enu(float(state[dyn.X]), float(state[dyn.Y]))
    u, v, r = frd_to_flu(float(state[dyn.U]), float(state[dyn.V]), float(state[dyn.R]))
    return {
        "header": header_fields(t),
        "id": vessel_id,
        "x_m": east,
        "y_m": north,
        "yaw_rad": psi_to_yaw(float(state[dyn.PSI])),
        "u_mps": u,
        "v_mps": v,
        "r_radps": r,
        "delta_rad": float(state[dyn.DELTA]),
        "delta_rate_radps": float(state[dyn.DELTA_DOT]),
        "delta_cmd_rad": float(state[dyn.DELTA_R]),
        "n_rps": float(state[dyn.N]),
        "radius_m": float(radius_m),
    }


def state_from_own_ship(msg: Any) -> tuple[np.ndarray, float]:
    """
    Full model state (NED) and time [s] of an OwnShipState message (rclpy or rosbags object).

    The message carries the whole state, the gear rate included, so a controller fed from the topic
    predicts from the same state as one fed in process.
    """
    s = np.zeros(dyn.STATE_SIZE)
    s[dyn.X], s[dyn.Y] = msg.y_m, msg.x_m
    s[dyn.PSI] = yaw_to_psi(msg.yaw_rad)
    s[dyn.U], s[dyn.V], s[dyn.R] = flu_to_frd(msg.u_mps, msg.v_mps, msg.r_radps)
    s[dyn.DELTA] = msg.delta_rad
    s[dyn.DELTA_DOT] = msg.delta_rate_radps
    s[dyn.DELTA_R] = msg.delta_cmd_rad
    s[dyn.N] = msg.n_rps
    return s, stamp_seconds(msg.header.stamp)


def own_ship_state_problems(msg: Any, max_speed_mps: float = 50.0) -> list[str]:
    """Reasons an OwnShipState cannot be used (non-finite or out-of-range fields); empty when fine."""
    problems = []
    for name in ("x_m", "y_m", "yaw_rad", "u_mps", "v_mps", "r_radps", "delta_rad", "delta_rate_radps",
                 "delta_cmd_rad", "n_rps", "radius_m"):
        value = getattr(msg, name)
        if not math.isfinite(value):
            problems.append(f"{name} is not finite ({value})")
    if problems:
        return problems
    if math.hypot(msg.u_mps, msg.v_mps) > max_speed_mps:
        problems.append(f"speed {math.hypot(msg.u_mps, msg.v_mps):.1f} m/s exceeds {max_speed_mps} m/s")
    if abs(msg.delta_rad) > math.pi / 2 or abs(msg.delta_cmd_rad) > math.pi / 2:
        problems.append("propulsion angle outside +-90 deg")
    if msg.n_rps < 0.0 or msg.n_rps > 1000.0:
        problems.append(f"thruster speed {msg.n_rps} r/s outside [0, 1000]")
    if msg.radius_m < 0.0:
        problems.append(f"radius_m {msg.radius_m} is negative")
    return problems


def pod_command_fields(t: float, state_t: float, delta_cmd: float, n_cmd: float, safe_stop: bool = False
                       ) -> dict[str, Any]:
    """``usv_msgs/PodCommand`` fields; ``state_t`` is the stamp of the state it answers [s]."""
    return {
        "header": header_fields(t, ""),
        "state_stamp": stamp_fields(state_t),
        "delta_cmd_rad": float(delta_cmd),
        "n_cmd_rps": float(n_cmd),
        "safe_stop": bool(safe_stop),
    }


def pod_command_problems(msg: Any, delta_max: float = math.pi / 2, n_max: float = 1000.0) -> list[str]:
    """Reasons a PodCommand cannot be applied; empty when fine."""
    problems = []
    for name in ("delta_cmd_rad", "n_cmd_rps"):
        value = getattr(msg, name)
        if not math.isfinite(value):
            problems.append(f"{name} is not finite ({value})")
    if problems:
        return problems
    if abs(msg.delta_cmd_rad) > delta_max:
        problems.append(f"delta_cmd_rad {msg.delta_cmd_rad} outside +-{delta_max}")
    if not 0.0 <= msg.n_cmd_rps <= n_max:
        problems.append(f"n_cmd_rps {msg.n_cmd_rps} outside [0, {n_max}]")
    return problems
