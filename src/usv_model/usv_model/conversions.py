"""
The rclpy side of the topic contract: QoS profiles by intent and a generic field-dict -> message builder.

This and ``*_node.py`` are the only modules that import rclpy (DESIGN.md). The field dictionaries come
from the pure ``msgfields`` modules of each package.
"""
from __future__ import annotations

import importlib
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: <ns>/state: the newest state only, reliably.
STATE_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
#: <ns>/pod_cmd: the newest command only, reliably.
COMMAND_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
#: ais/reports, targets, encounters: reliable with some backlog (reports must not be lost).
RELIABLE_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
#: obstacles, goal: latched for late joiners.
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: odom, cas/status, cas/predicted_path: the ROS default.
DEFAULT_QOS = QoSProfile(depth=10)
#: /clock as rclpy's TimeSource subscribes to it (best effort, depth 1); the publisher is reliable so
#: both best-effort and reliable subscribers match.
CLOCK_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)

_CLASS_CACHE: dict[str, type] = {}


def message_class(msgtype: str) -> type:
    """The rclpy message class of ``pkg/msg/Name`` (or ``pkg/Name``)."""
    cls = _CLASS_CACHE.get(msgtype)
    if cls is None:
        parts = msgtype.split("/")
        pkg, name = parts[0], parts[-1]
        cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
        _CLASS_CACHE[msgtype] = cls
    return cls


def to_ros(msgtype: str | type, fields: dict[str, Any]) -> Any:
    """Build an rclpy message from a (nested) field dict; missing fields keep their defaults."""
    cls = message_class(msgtype) if isinstance(msgtype, str) else msgtype
    msg = cls()
    _fill(msg, fields)
    return msg


def _fill(msg: Any, fields: dict[str, Any]) -> None:
    types = msg.get_fields_and_field_types()
    for name, value in fields.items():
        if name not in types:
            raise KeyError(f"{type(msg).__name__} has no field {name!r}")
        ftype = types[name]
        if isinstance(value, dict):
            _fill(getattr(msg, name), value)
        elif ftype.startswith("sequence<") and value and isinstance(value[0], dict):
            inner = ftype[len("sequence<"):-1]
            setattr(msg, name, [to_ros(inner, item) for item in value])
        else:
            setattr(msg, name, value)
