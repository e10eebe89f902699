"""
The simulator node (Execution layer stand-in for the boat): the usv_sim ``World`` of a scenario on ROS 2.

Publishes ``/clock``, ``/tf`` (``map`` -> ``<ns>/base_link`` of every vessel, the constant-velocity
ones as ``<id lower-case>/base_link``, with each odom) and, per pod-driven vessel namespace (``/usv``,
``/tv1``, ...), ``state`` at each control instant, ``odom`` (and ``fix`` when the scenario has an
``origin``) every ``odom_period_s``, ``ais/reports`` (the reports of the other vessels, as the world
transmits them, and an empty batch at each control instant) and ``obstacles`` (latched); takes
``pod_cmd``.

Pace (parameter ``real_time_factor``):

* ``0.0``, lockstep: at each control instant the node publishes the state and waits for the ``pod_cmd``
  whose ``state_stamp`` equals that state's stamp, up to ``lockstep_timeout_s`` of wall time; on timeout
  it keeps the last command and counts a missed deadline. Sim time runs as fast as the graph answers.
* ``> 0``: the world advances at that multiple of wall-clock pace and applies the newest command.

With ``lockstep_scene`` (the graph sets it when it has viz nodes) lockstep also waits, as long, for each
deciding vessel's ``viz/scene`` of the instant before the world steps on, so that a recorded bag has every
scene at its instant rather than as late as a loaded viz node delivers it (a timeout is counted in
``scene_timeouts``, not as a missed deadline).

Either way a vessel that has had no accepted ``pod_cmd`` for ``command_timeout_s`` (3 s) of sim time
gets the safe command (n -> 0, delta -> 0). Every ``pod_cmd`` is validated (finite, in range); a bad one
is dropped, counted and logged. The order of an instant is :class:`usv_sim.stepping.RunClock`'s, the one
the in-process loop runs too (goal checks, end checks, decisions, then the world steps); the waits of
lockstep are :class:`usv_sim.lockstep.Lockstep`'s.

At the end (own ship in its goal, or ``duration_s``) the node writes its run log (``log_path``, the 0.1 s
states of every vessel and the run summary) and exits with status 0.
"""
from __future__ import annotations

import json
import struct
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import NavSatFix
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from usv_cas.config import build_cas_config
from usv_core import msgfields
from usv_core.config import check_fields, param
from usv_core.msgfields import (
    base_link_frame,
    nav_sat_fix_fields,
    own_ship_state_fields,
    pod_command_problems,
    report_array_fields,
    stamp_nanoseconds,
    tf_message_fields,
)
from usv_core.topics import SCENE
from usv_model import dynamics as dyn
from usv_msgs.msg import ObstacleArray, OwnShipState, PodCommand, TargetTrackArray
from usv_ros.messages import to_ros
from usv_ros.node import InputGate, gate_summary, run_node, steady_timer
from usv_ros.params import ParameterSetupError, declare_config
from usv_ros.qos import CLOCK_QOS, DEFAULT_QOS, INPUT_QOS, LATCHED_QOS, STATE_QOS, STREAM_QOS, profile

from .lockstep import Lockstep
from .scenario import load_scenario
from .stepping import RunClock
from .vessels import PodVessel
from .world import DEFAULT_SUBSTEPS, OUTPUT_STEP_S, World

_NS = 1_000_000_000



@dataclass(frozen=True)
class SimNodeConfig:
    """The sim node's parameters."""

    scenario: str = param('', "Scenario name (bundled) or file (usv-scenario/1)")
    real_time_factor: float = param(
        0.0,
        "0 = lockstep with the controllers; > 0 = that multiple of wall-clock pace",
        minimum=0.0, maximum=100.0)
    substeps: int = param(DEFAULT_SUBSTEPS, "RK4 steps per 0.1 s output step", minimum=1, maximum=100)
    lockstep_timeout_s: float = param(
        2.0,
        "Lockstep: wall time to wait for the pod_cmd answering a state before keeping the last "
        "command (a missed deadline)",
        's', minimum=0.001, maximum=60.0)
    command_timeout_s: float = param(
        3.0,
        "Sim time without an accepted pod_cmd after which the vessel gets the safe command n = 0, "
        "delta = 0",
        's', minimum=0.1, maximum=3600.0)
    startup_timeout_s: float = param(
        120.0,
        "Wall time to wait for the graph before giving up",
        's', minimum=0.0, maximum=3600.0)
    settle_s: float = param(
        4.0,
        "Wall time to wait after the graph is complete (in the sim's view), for the other nodes to "
        "match each other, latched topics to reach late subscribers and every writer to match the "
        "recorder: longer than one 3 s heartbeat period of Fast DDS, which repairs a lost discovery message",
        's', minimum=0.0, maximum=60.0)
    wait_for_nodes: tuple[str, ...] = param(
        (),
        "Fully qualified names of nodes to wait for before t = 0",
        items=str)
    wait_for_subscriptions: tuple[str, ...] = param(
        (),
        "Entries 'NODE_FQN TOPIC': before t = 0 each node must subscribe to its topic (the recorder"
        " to everything it records)",
        items=str)
    lockstep_scene: bool = param(False, "Lockstep: also wait for each deciding vessel's viz/scene of the "
                                 "instant (up to lockstep_timeout_s) before stepping on")
    min_state_subscribers: int = param(
        3,
        "Subscribers each vessel's state topic must have before t = 0 (tracker, colregs, fcsmpc)",
        minimum=0, maximum=100)
    odom_period_s: float = param(
        0.1,
        "Period of odom at real-time pace (sim time)",
        's', minimum=0.1, maximum=3600.0)
    lockstep_odom_period_s: float = param(
        1.0,
        "Period of odom in lockstep (sim time): the graph's message rate bounds the lockstep speed",
        "s", minimum=0.1, maximum=3600.0)
    log_path: str = param('', "Where to write the run log (.npz with a .json summary beside it); '' = none")
    progress_period_s: float = param(
        20.0,
        "Sim time between progress log lines; 0 = none",
        "s", minimum=0.0, maximum=1000000.0)

    def __post_init__(self) -> None:
        check_fields(self, "sim parameter")


def scene_stamp_ns(data: bytes) -> int | None:
    """
    Stamp [ns] of a serialized MarkerArray: its first marker's header, read from the CDR bytes in place
    (4-byte encapsulation, uint32 marker count, then int32 sec, uint32 nanosec; little-endian CDR only).
    """
    if len(data) < 16 or data[1] != 0x01:  # CDR_LE
        return None
    count, sec, nanosec = struct.unpack_from("<IiI", data, 4)
    return sec * _NS + nanosec if count else None


class _VesselIo:
    """Publishers, subscription and command bookkeeping of one pod-driven vessel."""

    def __init__(self, node: Node, vessel: PodVessel, namespace: str, geodetic: bool,
                 lockstep_scene: bool):
        self.vessel = vessel
        self.ns = namespace.rstrip("/")
        self.state_pub = node.create_publisher(OwnShipState, f"{self.ns}/state", STATE_QOS)
        self.odom_pub = node.create_publisher(Odometry, f"{self.ns}/odom", DEFAULT_QOS)
        self.fix_pub = node.create_publisher(NavSatFix, f"{self.ns}/fix", DEFAULT_QOS) if geodetic else None
        self.frame = base_link_frame(self.ns)
        self.reports_pub = node.create_publisher(TargetTrackArray, f"{self.ns}/ais/reports", STREAM_QOS)
        self.obstacles_pub = node.create_publisher(ObstacleArray, f"{self.ns}/obstacles", LATCHED_QOS)
        self.gate = InputGate(node, f"{self.ns}/pod_cmd")
        self.latest_cmd: PodCommand | None = None
        self.cmd_sim_t = 0.0            # sim time of the last accepted command (0 = the start)
        self.missed_deadlines = 0
        self.safe_stops = 0
        self.commands_applied = 0
        self.safe_active = False
        node.create_subscription(PodCommand, f"{self.ns}/pod_cmd", self.on_pod_cmd, INPUT_QOS)
        self.scene_ns = -1              # stamp of the newest viz/scene (lockstep_scene)
        self.scene_timeouts = 0
        if lockstep_scene:
            node.create_subscription(MarkerArray, f"{self.ns}/viz/scene", self.on_scene,
                                     profile(SCENE.qos, 10), raw=True)
        self.kick: Any = None
        self.now_sim = lambda: 0.0

    def on_scene(self, data: bytes) -> None:
        """A scene arrived: only its stamp matters (the first marker's header; CDR read in place)."""
        stamp = scene_stamp_ns(data)
        if stamp is not None and stamp > self.scene_ns:
            self.scene_ns = stamp
            if self.kick is not None:
                self.kick()

    def on_pod_cmd(self, msg: PodCommand) -> None:
        if not self.gate.admit(pod_command_problems(msg, self.vessel.params.delta_max_rad * 3.0,
                                                    self.vessel.params.n_max_rps * 1.5)):
            return
        self.latest_cmd = msg
        if self.kick is not None:
            self.kick()


#: The config classes (and parameter-name prefixes) this node declares its parameters from.
CONFIG_CLASSES = ((SimNodeConfig, ""),)


class SimNode(Node):
    """The world of a scenario on ROS 2 (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__("sim")
        self.config = declare_config(self, SimNodeConfig)
        if not self.config.scenario:
            raise ParameterSetupError("parameter 'scenario' is required (a bundled name or a usv-scenario/1 "
                                      "file)")
        self.scenario = load_scenario(self.config.scenario)
        self.world = World.from_scenario(self.scenario, substeps=self.config.substeps)
        self.finished: Future = Future()
        self.clock_pub = self.create_publisher(Clock, "/clock", CLOCK_QOS)
        self.tf_pub = self.create_publisher(TFMessage, "/tf", DEFAULT_QOS)
        self.origin = self.scenario.origin
        self.frames = {s.id: base_link_frame(s.namespace) for s in self.scenario.all_vessels}
        self.io: dict[str, _VesselIo] = {}
        intervals = {}
        for vessel in self.world.pod_vessels():
            cas = build_cas_config(vessel.spec.cas, f"{self.scenario.source}: {vessel.id}.cas", vessel.params)
            intervals[vessel.id] = max(1, round(cas.mpc.control_interval_s / OUTPUT_STEP_S))
            io = _VesselIo(self, vessel, vessel.spec.namespace, self.origin is not None,
                           self.config.lockstep_scene and self.config.real_time_factor == 0.0)
            io.kick = self._kick
            self.io[vessel.id] = io
        self.clock = RunClock(self.scenario, self.world, intervals)
        self.lockstep = Lockstep(self.config.lockstep_timeout_s)
        odom_period = self.config.odom_period_s if self.config.real_time_factor > 0.0 \
            else self.config.lockstep_odom_period_s
        self.odom_steps = max(1, round(odom_period / OUTPUT_STEP_S))
        self._report_buffer: list = []
        self.phase = "startup"
        self.start_wall = time.monotonic()
        self.ready_wall: float | None = None
        self.run_wall0 = 0.0
        self.next_progress = self.config.progress_period_s
        self.log_cmd: list[tuple[float, str, float, float, bool]] = []
        self._work = steady_timer(self, 1e-4, self._on_work, autostart=False)
        self._watch = steady_timer(self, 0.02, self._on_watch)
        self._pace = None
        if self.config.real_time_factor > 0.0:
            self._pace = steady_timer(self, OUTPUT_STEP_S / self.config.real_time_factor, self._on_pace,
                                      autostart=False)
        rtf = self.config.real_time_factor
        mode = "lockstep" if rtf == 0.0 else f"{rtf}x real time"
        self.get_logger().info(f"scenario {self.scenario.name} ({self.scenario.source}), {mode}, vessels "
                               f"{list(self.world.vessels)}; waiting for the graph")

    # ------------------------------------------------------------------ callbacks and timers
    def _kick(self) -> None:
        if self.phase == "await":
            self._work.reset()

    def _on_work(self) -> None:
        self._work.cancel()
        if self.phase == "await":
            self._advance_lockstep()

    def _on_watch(self) -> None:
        now = time.monotonic()
        if self.phase == "startup":
            self._check_startup(now)
        elif self.phase == "await" and self.lockstep.expired(now):
            self._advance_lockstep()

    def _on_pace(self) -> None:
        if self.phase != "running":
            return
        self._apply_latest_commands()
        if self._at_instant_end_checks():
            return
        self._publish_states_due()
        self._step_world()

    # ------------------------------------------------------------------ start-up
    def _graph_complete(self) -> bool:
        names = {f"{ns.rstrip('/')}/{n}" for n, ns in self.get_node_names_and_namespaces()}
        if any(fqn not in names for fqn in self.config.wait_for_nodes):
            return False
        if not self._subscriptions_complete():
            return False
        for io in self.io.values():
            if self.count_publishers(f"{io.ns}/pod_cmd") < 1:
                return False
            if self.count_subscribers(f"{io.ns}/state") < self.config.min_state_subscribers:
                return False
        return True

    def _subscriptions_complete(self) -> bool:
        """Whether every ``NODE_FQN TOPIC`` entry of wait_for_subscriptions is subscribed (graph view)."""
        wanted: dict[str, set[str]] = {}
        for entry in self.config.wait_for_subscriptions:
            fqn, _, topic = entry.partition(" ")
            wanted.setdefault(fqn, set()).add(topic)
        for fqn, topics in wanted.items():
            ns, _, name = fqn.rpartition("/")
            try:
                have = {t for t, _types in self.get_subscriber_names_and_types_by_node(name, ns or "/")}
            except RuntimeError:  # NodeNameNonExistentError: not (or no longer) in the graph
                return False
            if not topics <= have:
                return False
        return True

    def _check_startup(self, now: float) -> None:
        if self.ready_wall is None:
            if self._graph_complete():
                self.ready_wall = now
            elif self.config.startup_timeout_s and now - self.start_wall > self.config.startup_timeout_s:
                self.get_logger().error("the graph did not come up within startup_timeout_s; ending")
                self._finish("startup timeout")
            return
        if now - self.ready_wall < self.config.settle_s:
            return
        self.get_logger().info("graph complete; t = 0")
        self.run_wall0 = time.monotonic()
        stamp = 0.0
        for io in self.io.values():
            io.obstacles_pub.publish(to_ros(ObstacleArray, msgfields.obstacle_array_fields(
                self.world.obstacles, stamp)))
        self._publish_clock()
        self._publish_poses(stamp)
        self._publish_reports(self.world.reports(), control_instant=True)
        if self._pace is not None:
            self.phase = "running"
            self._pace.reset()
        else:
            self.phase = "stepping"
            self._advance_lockstep()

    # ------------------------------------------------------------------ the loop
    def _advance_lockstep(self) -> None:
        """Resolve the instant's waits (answered or timed out), then step until the next instant."""
        if self.lockstep.waiting:
            for vid, io in self.io.items():
                self.lockstep.scene_seen(vid, io.scene_ns)
                cmd = io.latest_cmd
                if cmd is not None and self.lockstep.answered(vid, stamp_nanoseconds(cmd.state_stamp)):
                    self._apply(io, cmd.delta_cmd_rad, cmd.n_cmd_rps, cmd.safe_stop)
                    io.cmd_sim_t = self.world.t
            if self.lockstep.waiting and not self.lockstep.expired(time.monotonic()):
                self.phase = "await"
                return
            missed_cmd, missed_scene = self.lockstep.close()
            for vid in missed_cmd:
                io = self.io[vid]
                io.missed_deadlines += 1
                self.get_logger().warning(f"{io.ns}: no pod_cmd for the state at t = {self.world.t:.1f} s "
                                          f"within {self.config.lockstep_timeout_s} s ({io.missed_deadlines} "
                                          "missed deadlines); keeping the last command",
                                          throttle_duration_sec=2.0)
                self._safe_if_silent(io)
            for vid in missed_scene:
                io = self.io[vid]
                io.scene_timeouts += 1
                self.get_logger().warning(f"{io.ns}: no viz/scene for t = {self.world.t:.1f} s within "
                                          f"{self.config.lockstep_timeout_s} s ({io.scene_timeouts} so far)",
                                          throttle_duration_sec=2.0)
            self._step_world()
        self.phase = "stepping"
        while self.phase == "stepping":
            if self._at_instant_end_checks():
                return
            if self._publish_states_due():
                self.phase = "await"
                return
            self._step_world()

    def _at_instant_end_checks(self) -> bool:
        """Goal and end checks of the instant (usv_sim.stepping, as in process); True when the run ended."""
        for vid in self.clock.arrivals():
            self.get_logger().info(f"{vid} reached its goal at t = {self.world.t:.1f} s")
        reason = self.clock.end_reason()
        if reason is not None:
            self._finish(reason)
            return True
        return False

    def _publish_states_due(self) -> bool:
        """Publish the state of every vessel on its grid now; True when some decide (lockstep waits)."""
        t = self.world.t
        for vid, io in self.io.items():
            if self.clock.on_grid(vid):
                vessel = io.vessel
                io.state_pub.publish(to_ros(OwnShipState, own_ship_state_fields(vessel.state, t, vid,
                                                                                vessel.radius_m)))
        deciders = [v.id for v in self.clock.deciders()]
        if self._pace is not None or not deciders:
            return False
        self.lockstep.open(time.monotonic(), round(t * _NS), deciders, self.config.lockstep_scene)
        return True

    def _step_world(self) -> None:
        reports = self.clock.step()
        t = self.world.t
        at_instant = any(self.clock.on_grid(vid) for vid in self.io)
        lockstep = self._pace is None
        # Lockstep: /clock and the report batch once per control instant (sim time jumps; each batch holds
        # every report since the last instant with its own stamp), so that the graph's message rate, not
        # the 0.1 s world step, bounds the speed. Real time: every step.
        self._report_buffer.extend(reports)
        if at_instant or not lockstep:
            self._publish_clock()
            self._publish_reports(self._report_buffer, control_instant=at_instant)
            self._report_buffer = []
        if self.clock.i % self.odom_steps == 0:
            self._publish_poses(t)
        if self.config.progress_period_s and t + 1e-9 >= self.next_progress:
            self.next_progress += self.config.progress_period_s
            wall = time.monotonic() - self.run_wall0
            own = self.world.own.vessel_state()
            self.get_logger().info(f"t = {t:.0f} s ({t / wall if wall > 0 else 0:.1f}x real time), own ship "
                                   f"at east {own.y:.0f} m north {own.x:.0f} m, {own.speed:.1f} m/s")

    def _apply_latest_commands(self) -> None:
        """Real-time pace: apply each vessel's newest command once; the 3 s rule otherwise."""
        for io in self.io.values():
            cmd = io.latest_cmd
            if io.vessel.finished:
                continue
            if cmd is not None:
                io.latest_cmd = None
                self._apply(io, cmd.delta_cmd_rad, cmd.n_cmd_rps, cmd.safe_stop)
                io.cmd_sim_t = self.world.t
            else:
                self._safe_if_silent(io)

    def _apply(self, io: _VesselIo, delta: float, n: float, safe: bool) -> None:
        self.world.apply_command(io.vessel.id, float(delta), float(n))
        io.commands_applied += 1
        if io.safe_active:
            self.get_logger().info(f"{io.ns}: pod_cmd received again; control resumed at t = "
                                   f"{self.world.t:.1f} s")
            io.safe_active = False
        self.log_cmd.append((self.world.t, io.vessel.id, float(delta), float(n), bool(safe)))

    def _safe_if_silent(self, io: _VesselIo) -> None:
        silent = self.world.t - io.cmd_sim_t
        if silent + 1e-9 >= self.config.command_timeout_s and not io.safe_active:
            self.world.apply_command(io.vessel.id, 0.0, 0.0)
            io.safe_active = True
            io.safe_stops += 1
            self.log_cmd.append((self.world.t, io.vessel.id, 0.0, 0.0, True))
            self.get_logger().warning(f"{io.ns}: no pod_cmd for {silent:.1f} s of sim time: safe command "
                                      "(n = 0, delta = 0)")

    # ------------------------------------------------------------------ output
    def _publish_poses(self, t: float) -> None:
        """Publish odom (and fix) of each pod-driven vessel and /tf of every vessel."""
        for io in self.io.values():
            state = io.vessel.state
            io.odom_pub.publish(to_ros(Odometry, msgfields.odometry_fields(state, t, io.frame)))
            if io.fix_pub is not None:
                io.fix_pub.publish(to_ros(NavSatFix, nav_sat_fix_fields(
                    self.origin, float(state[dyn.X]), float(state[dyn.Y]), t, io.frame)))
        poses = []
        for vid, vessel in self.world.vessels.items():
            vs = vessel.vessel_state()
            psi = float(vessel.state[dyn.PSI]) if isinstance(vessel, PodVessel) else vs.course
            poses.append((self.frames[vid], vs.x, vs.y, psi))
        self.tf_pub.publish(to_ros(TFMessage, tf_message_fields(poses, t)))

    def _publish_clock(self) -> None:
        self.clock_pub.publish(to_ros(Clock, msgfields.clock_fields(self.world.t)))

    def _publish_reports(self, reports: list, control_instant: bool) -> None:
        if not reports and not control_instant:
            return
        t = self.world.t
        for vid, io in self.io.items():
            others = [r for r in reports if r.id != vid]
            if others or control_instant:  # an empty batch marks a control instant (tracker sync)
                io.reports_pub.publish(to_ros(TargetTrackArray, report_array_fields(others, t)))

    def run_summary(self, reason: str) -> dict[str, Any]:
        """The run summary (also the .json beside the run log)."""
        wall = time.monotonic() - self.run_wall0 if self.run_wall0 else 0.0
        own = self.world.own_id
        return {
            "scenario": self.scenario.name,
            "end_reason": reason,
            "sim_time_s": self.world.t,
            "wall_time_s": wall,
            "speed_ratio": self.world.t / wall if wall > 0 else None,
            "reached_goal": self.clock.goal_by.get(own) is not None,
            "time_to_goal_s": self.clock.goal_by.get(own),
            "goal_reached_by": self.clock.goal_by,
            "real_time_factor": self.config.real_time_factor,
            "vessels": {vid: {"namespace": io.ns, "missed_deadlines": io.missed_deadlines,
                              "scene_timeouts": io.scene_timeouts,
                              "safe_stops": io.safe_stops, "commands_applied": io.commands_applied,
                              "pod_cmd_dropped": io.gate.dropped}
                        for vid, io in self.io.items()},
        }

    def _finish(self, reason: str) -> None:
        if self.phase == "done":
            return
        self.phase = "done"
        if self._pace is not None:
            self._pace.cancel()
        summary = self.run_summary(reason)
        print(f"[INFO] run ended ({reason}) at t = {self.world.t:.1f} s; "
                               f"{gate_summary(io.gate for io in self.io.values())}; summary "
                               f"{json.dumps(summary['vessels'])}", flush=True)
        if self.config.log_path:
            self.write_log(Path(self.config.log_path), summary)
        if not self.finished.done():
            self.finished.set_result(reason)

    def exit_status(self) -> int:
        """3 when the graph never came up, else 0."""
        return 3 if self.finished.done() and self.finished.result() == "startup timeout" else 0

    def interrupted(self) -> None:
        """Ctrl-C: end the run where it is (the log is written as at a normal end)."""
        if self.phase not in ("done", "startup"):
            self._finish("interrupted")

    def write_log(self, path: Path, summary: dict[str, Any]) -> None:
        """Write the 0.1 s states of every vessel (``.npz``) and the summary (``.json``)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        t_axis, logs = self.clock.trace.finished()
        arrays: dict[str, np.ndarray] = {"t": t_axis}
        for vid, log in logs.items():
            arrays[f"states/{vid}"] = log.states
            arrays[f"course/{vid}"] = log.course
            arrays[f"speed/{vid}"] = log.speed
        if self.log_cmd:
            arrays["commands_t"] = np.asarray([c[0] for c in self.log_cmd])
            arrays["commands"] = np.asarray([[c[2], c[3], float(c[4])] for c in self.log_cmd])
            arrays["commands_vessel"] = np.asarray([c[1] for c in self.log_cmd])
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, **arrays)
        tmp.replace(path)
        path.with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")


def main(args: list[str] | None = None) -> int:
    """Run the sim node until the scenario ends (status 0), Ctrl-C, or a start-up timeout (status 3)."""
    return run_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
