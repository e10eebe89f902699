"""
rclpy helpers every usv-cas node shares: the ``main()``, steady-clock timers, input gates.

* :func:`run_node`: the whole ``main()`` of a node that spins until Ctrl-C (STYLE.md's pattern), and
  ends quietly with status 0 when the context goes away under it (launch's shutdown races).
* :func:`steady_timer`: a timer on the steady clock, for work that must run while sim time stands still
  (lockstep) and for watchdogs.
* :class:`InputGate`: the validation edge of a subscription: a bad message is dropped, counted and
  logged (throttled), and the node keeps running.

Parameters are :mod:`usv_ros.params`', QoS :mod:`usv_ros.qos`', the control-instant synchroniser
:mod:`usv_ros.sync`'.
"""
from __future__ import annotations

import faulthandler
import math
import os
import signal
import threading
from collections.abc import Callable, Iterable, Sequence

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.timer import Timer

from usv_core.errors import UsvCasError
from usv_core.topics import graph_topics

from .messages import message_class
from .qos import profile

#: Throttle of the "dropped a bad message" warnings [s of wall time].
BAD_INPUT_LOG_THROTTLE_S = 5.0
#: Longest wall time the way out of a node (``destroy_node``, ``try_shutdown``, the interpreter's exit)
#: may take before the process dumps its Python stacks to stderr and ends with status 1 [s]. DDS teardown
#: can hang in C++ (seen once in fifteen ``make demo`` runs: the task node, its summary printed, stuck
#: with its signal handlers unable to run); the node's work and outputs are complete by then, so it must
#: not wait for launch's SIGKILL.
TEARDOWN_TIMEOUT_S = 5.0


def steady_timer(node: Node, period_s: float, callback: Callable[[], None], autostart: bool = True) -> Timer:
    """A timer of ``period_s`` wall seconds on the steady clock; ``autostart=False`` creates it cancelled."""
    timer = node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))
    if not autostart:
        timer.cancel()
    return timer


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


def subscribe_graph_topics(node: Node, namespaces: Sequence[str], geodetic: bool, depth: int,
                           callback_for: Callable[[str], Callable[[bytes], None]]) -> list[str]:
    """
    Subscribe ``node`` to every graph topic (``usv_core.topics.graph_topics``) as serialized messages,
    with the topic's QoS intent and a queue of ``depth``; ``callback_for(name)`` makes each callback.
    Returns the topic names.
    """
    names = []
    for name, topic in graph_topics(list(namespaces), geodetic):
        node.create_subscription(message_class(topic.msgtype), name, callback_for(name),
                                 profile(topic.qos, depth), raw=True)
        names.append(name)
    return names


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """
    The ``main()`` of a node: init, build, spin until Ctrl-C, external shutdown or the node's own end,
    then wind down; returns the process exit status.

    * A node with a ``finished`` future (the sim, the player) spins until it completes, and its
      ``exit_status()`` (if it has one) is the status; other nodes spin until shut down (status 0).
    * Ctrl-C calls the node's ``interrupted()`` if it has one (e.g. write the run log so far).
    * A usv-cas error while building the node (a parameter out of range, a missing file) is printed on
      one line naming the node and ends the process with status 2, without a traceback.
    * When the context is shut down under a spinning node (launch's shutdown racing the executor's wait
      set: ``RCLError: the given context is not valid``), the node ends quietly with status 0.
    * On the way out ``close()`` runs if the node has one (close a bag), then ``summary()`` is printed if
      it has one: on plain stdout, because rosout is gone by then and the launcher prefixes the line
      with the node's name. While the node winds down, SIGINT and SIGTERM are noted, not raised (a
      second Ctrl-C, or launch's SIGTERM, must not cut a bag's close short); SIGKILL still ends it.
    * The way out after that (rclpy's teardown, then the interpreter's exit) is bounded by
      :data:`TEARDOWN_TIMEOUT_S` (faulthandler's watchdog, a C thread that needs no GIL): a hang there ends
      the process with status 1 and the Python stacks on stderr. The watchdog stays armed when this
      returns, so ``run_node`` must be the end of the process (``raise SystemExit(run_node(...))``).
    """
    before = _python_handlers()
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = make_node()
        finished = getattr(node, "finished", None)
        if finished is not None:
            rclpy.spin_until_future_complete(node, finished)
            status = int(node.exit_status()) if hasattr(node, "exit_status") else 0
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        _defer_stop_signals(node.get_name() if node is not None else "node")
        if node is not None and hasattr(node, "interrupted"):
            node.interrupted()
    except UsvCasError as exc:
        name = node.get_name() if node is not None else getattr(make_node, "__name__", "node")
        print(f"[ERROR] {name}: {exc}", flush=True)
        status = 2
    except RCLError:
        if rclpy.ok():
            raise
    finally:
        _defer_stop_signals(node.get_name() if node is not None else "node")
        if node is not None:
            if hasattr(node, "close"):
                node.close()
            if hasattr(node, "summary"):
                print(f"[INFO] {node.summary()}", flush=True)
        # armed for the rest of the process's life (faulthandler's exit cancels it): teardown and exit
        faulthandler.dump_traceback_later(TEARDOWN_TIMEOUT_S, exit=True)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        _restore_handlers(before)
    return status


#: The signals that ask a node to stop (Ctrl-C; launch's and systemd's SIGTERM).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _python_handlers() -> dict[int, object]:
    """The Python-level handlers of :data:`STOP_SIGNALS` (before rclpy installs its own)."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}


def _defer_stop_signals(name: str) -> None:
    """From now on a stop signal is only reported: the node is finishing already."""
    if threading.current_thread() is not threading.main_thread():
        return

    def note(signum: int, _frame: object) -> None:
        # os.write, not print: the handler may interrupt a print of the main code (reentrant call)
        os.write(1, f"[INFO] {name}: {signal.Signals(signum).name} while shutting down: finishing first\n"
                 .encode())

    for sig in STOP_SIGNALS:
        signal.signal(sig, note)


def _restore_handlers(handlers: dict[int, object]) -> None:
    for sig, handler in handlers.items():
        if handler is not None:  # None: installed from C, nothing to restore from Python
            signal.signal(sig, handler)
