"""
rclpy helpers every usv-cas node shares: parameters with descriptors, steady-clock timers, input gates.

This module imports rclpy (its name ends in ``_node``, DESIGN.md's rule); the cores never import it.

* :class:`ParamSpec` / :func:`declare_parameters`: each parameter declared once with a
  ``ParameterDescriptor`` (description, range); the node reads the values into its frozen dataclass.
* :func:`steady_timer`: a timer on the steady clock, for work that must run while sim time stands still
  (lockstep) and for watchdogs.
* :func:`run_node`: the whole ``main()`` of a node that spins until Ctrl-C (STYLE.md's pattern).
* :class:`InputGate`: the validation edge of a subscription: a bad message is dropped, counted and
  logged (throttled), and the node keeps running.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.timer import Timer

#: Subscriptions of the depth-1 topics (state, pod_cmd) as their consumers create them: compatible with
#: the depth-1 publishers, but a reader queue of 10, so that a bad message from another writer arriving
#: together with the good one cannot push the good one out before the callback validates both.
INPUT_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
#: Subscriptions of the latched topics (goal, obstacles): transient local like their publishers, with a
#: queue of 10 for the same reason (a bad late message must not displace the latched good one).
LATCHED_INPUT_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                               reliability=ReliabilityPolicy.RELIABLE,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Throttle of the "dropped a bad message" warnings [s of wall time].
BAD_INPUT_LOG_THROTTLE_S = 5.0


@dataclass(frozen=True)
class ParamSpec:
    """
    One node parameter: name, default (its type is the parameter's type), description and range.

    ``minimum``/``maximum`` apply to numbers; a string-array parameter takes ``default=[""]``-free
    lists via ``string_array=True``.
    """

    name: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    string_array: bool = False


def _descriptor(spec: ParamSpec) -> ParameterDescriptor:
    desc = ParameterDescriptor(description=spec.description)
    if isinstance(spec.default, bool) or spec.string_array:
        return desc
    if isinstance(spec.default, float) and (spec.minimum is not None or spec.maximum is not None):
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(spec.minimum if spec.minimum is not None else -1e300),
            to_value=float(spec.maximum if spec.maximum is not None else 1e300), step=0.0)]
    elif isinstance(spec.default, int) and (spec.minimum is not None or spec.maximum is not None):
        desc.integer_range = [IntegerRange(
            from_value=int(spec.minimum if spec.minimum is not None else -(2**62)),
            to_value=int(spec.maximum if spec.maximum is not None else 2**62), step=1)]
    return desc


def declare_parameters(node: Node, specs: Iterable[ParamSpec]) -> dict[str, Any]:
    """Declare every spec on ``node`` and return ``{name: value}`` (string arrays as tuples)."""
    from rclpy.parameter import Parameter

    values: dict[str, Any] = {}
    for spec in specs:
        if spec.string_array:
            param = node.declare_parameter(spec.name, Parameter.Type.STRING_ARRAY, _descriptor(spec))
            value = param.value
            values[spec.name] = tuple(value) if value is not None else tuple(spec.default)
        else:
            values[spec.name] = node.declare_parameter(spec.name, spec.default, _descriptor(spec)).value
    return values


def steady_timer(node: Node, period_s: float, callback: Callable[[], None], autostart: bool = True) -> Timer:
    """A timer of ``period_s`` wall seconds on the steady clock; ``autostart=False`` creates it cancelled."""
    timer = node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))
    if not autostart:
        timer.cancel()
    return timer


#: A state is a new control instant when this fraction of the control interval has passed since the last
#: one answered: the simulator publishes state once per instant, a boat's bridge may publish faster and with
#: jitter, and the decision layers still work once per control interval.
CONTROL_INSTANT_FRACTION = 0.95


def is_new_control_instant(stamp_ns: int, done_ns: int, interval_s: float) -> bool:
    """Whether a state stamped ``stamp_ns`` opens a control instant after the one answered at ``done_ns``."""
    return done_ns < 0 or stamp_ns - done_ns >= CONTROL_INSTANT_FRACTION * interval_s * 1e9


def finite(values: Sequence[float]) -> bool:
    """Whether every value is a finite number."""
    return all(math.isfinite(v) for v in values)


class InputGate:
    """
    Count and log (throttled) the messages a node drops on one topic.

    Parameters
    ----------
    node : Node
    topic : str
        Topic name for the messages.
    """

    def __init__(self, node: Node, topic: str):
        self._node = node
        self.topic = topic
        self.accepted = 0
        self.dropped = 0

    def admit(self, problems: Sequence[str]) -> bool:
        """True (and count it accepted) when ``problems`` is empty; else drop, count and warn."""
        if not problems:
            self.accepted += 1
            return True
        self.dropped += 1
        self._node.get_logger().warning(
            f"dropped message on {self.topic} ({self.dropped} so far): {'; '.join(problems)}",
            throttle_duration_sec=BAD_INPUT_LOG_THROTTLE_S)
        return False

    def reject(self, reason: str) -> bool:
        """Drop a message for ``reason`` (count and warn); returns False."""
        return self.admit([reason])


def gate_summary(gates: Iterable[InputGate]) -> str:
    """``topic: accepted/dropped`` of each gate, for the node's final log line."""
    return ", ".join(f"{g.topic}: {g.accepted} ok / {g.dropped} dropped" for g in gates)


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """
    The ``main()`` of a node: init, build, spin until Ctrl-C or external shutdown, then wind down.

    On the way out the node's ``close()`` runs if it has one (close a bag, release the outputs), then
    its ``summary()`` is printed if it has one: on plain stdout, because the context is shut down by then
    (no rosout) and the launcher prefixes the line with the node's name. Returns the exit status 0.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            if hasattr(node, "close"):
                node.close()
            if hasattr(node, "summary"):
                print(f"[INFO] {node.summary()}", flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
