"""
The in-process closed loop: the world, and for every pod-driven vessel its tracker, COLREGs assessment
and FCS-MPC, in one process without ROS (the same cores the node graph runs).

Each control interval (1 s, Table 2) every pod-driven vessel still under way decides from its tracks
(reports dead-reckoned to the control instant) and the static obstacles; the command is applied at that
instant (the paper's zero-latency assumption) and held while the world advances in 0.1 s steps, whose
reports feed the trackers. The run ends when the own ship is inside its goal radius or at ``duration_s``.
A cooperative vessel that reaches its goal stops deciding and keeps station there, at rest. The order
of an instant is :mod:`usv_sim.stepping`'s, which the sim node follows too.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TextIO

import numpy as np

from usv_cas.chain import AgentStep, CasAgent
from usv_cas.config import build_cas_config
from usv_core.types import TargetReport

from .scenario import Scenario
from .stepping import RunClock, VesselLog
from .world import DEFAULT_SUBSTEPS, OUTPUT_STEP_S, World


@dataclass
class RunLog:
    """
    Everything a run produced, for the output writers (trajectory, metrics, bag, report).

    Attributes
    ----------
    scenario : Scenario
    t : ndarray, shape (N,)
        Sample times [s], every 0.1 s from 0.
    vessels : dict of VesselLog
        Own ship first.
    decisions : dict of list of AgentStep
        Per pod-driven vessel, one entry per control instant.
    reports : list of (int, list of TargetReport)
        Sample index and the reports transmitted then.
    reached_goal : bool
    time_to_goal_s : float or None
    goal_reached_by : dict of float or None
        For every pod-driven vessel, when it reached its goal.
    wall_time_s : float
        Wall time of the loop itself (outputs not included) [s].
    """

    scenario: Scenario
    t: np.ndarray
    vessels: dict[str, VesselLog]
    decisions: dict[str, list[AgentStep]]
    reports: list[tuple[int, list[TargetReport]]]
    reached_goal: bool
    time_to_goal_s: float | None
    goal_reached_by: dict[str, float | None] = field(default_factory=dict)
    wall_time_s: float = 0.0
    agents: dict[str, CasAgent] = field(default_factory=dict, repr=False)

    @property
    def own(self) -> VesselLog:
        """The own ship's log."""
        return self.vessels[self.scenario.own.id]

    @property
    def sim_time_s(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1]) if len(self.t) else 0.0

    @property
    def speed_ratio(self) -> float:
        """Simulated time over wall time of the loop."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


def make_agents(scenario: Scenario, world: World) -> dict[str, CasAgent]:
    """A :class:`CasAgent` for every pod-driven vessel (own ship and ``cas`` vessels)."""
    agents = {}
    for vessel in world.pod_vessels():
        spec = vessel.spec
        config = build_cas_config(spec.cas, f"{scenario.source}: {spec.id}.cas", vessel.params)
        assert spec.goal is not None
        agents[spec.id] = CasAgent(spec.id, vessel.params, config, spec.goal)
        agents[spec.id].warm_up(vessel.state, world.obstacles)
    return agents


class ProgressLine:
    """A one-line progress indicator on a terminal (rewritten in place), at most ~5 updates a second."""

    def __init__(self, stream: TextIO | None, duration_s: float, name: str):
        self.stream = stream
        self.duration_s = duration_s
        self.name = name
        self._start = time.perf_counter()
        self._last = -1.0
        # On a terminal the line is redrawn in place; into a file or pipe only the final state is written.
        self._live = bool(stream is not None and getattr(stream, "isatty", lambda: False)())

    def update(self, t: float, force: bool = False) -> None:
        if self.stream is None or not (self._live or force):
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.2:
            return
        self._last = now
        wall = now - self._start
        ratio = f"{t / wall:6.0f}x" if wall > 0 else "     -"
        start = "\r" if self._live else ""
        self.stream.write(f"{start}{self.name}: t = {t:6.1f} s of {self.duration_s:.0f} s  "
                          f"({ratio} real time)")
        self.stream.flush()

    def done(self) -> None:
        if self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()


def run_scenario(scenario: Scenario, *, substeps: int = DEFAULT_SUBSTEPS,
                 progress: TextIO | None = None,
                 on_decision: Callable[[AgentStep], None] | None = None,
                 on_step: Callable[[float, World], None] | None = None) -> RunLog:
    """
    Run the closed loop of ``scenario`` to the own ship's goal or ``duration_s``.

    Parameters
    ----------
    scenario : Scenario
    substeps : int
        RK4 steps per 0.1 s.
    progress : text stream, optional
        Where to draw the progress line (e.g. ``sys.stderr``); nothing when None.
    on_decision : callable, optional
        Called with every :class:`AgentStep` (e.g. for live plotting).
    on_step : callable, optional
        Called as ``on_step(t, world)`` after every 0.1 s step (and at t = 0) with the world as it is then:
        an observer (a live view, a ground-station stream, a wall-clock pacer); it must not change the world.

    Returns
    -------
    RunLog
    """
    world = World.from_scenario(scenario, substeps=substeps)
    agents = make_agents(scenario, world)
    intervals = {vid: max(1, round(a.config.mpc.control_interval_s / OUTPUT_STEP_S))
                 for vid, a in agents.items()}
    clock = RunClock(scenario, world, intervals)
    decisions: dict[str, list[AgentStep]] = {vid: [] for vid in agents}
    reports_log: list[tuple[int, list[TargetReport]]] = []
    line = ProgressLine(progress, scenario.duration_s, scenario.name)

    def feed(reports: list[TargetReport]) -> None:
        for agent in agents.values():
            for report in reports:
                if report.id != agent.vessel_id:
                    agent.tracker.update(report)

    wall0 = time.perf_counter()
    reports = world.reports()
    reports_log.append((0, reports))
    feed(reports)
    if on_step is not None:
        on_step(world.t, world)
    while True:
        clock.arrivals()
        if clock.end_reason() is not None:
            break
        t = clock.t
        for vessel in clock.deciders():
            step = agents[vessel.id].decide(t, vessel.state, vessel.vessel_state(), world.obstacles)
            world.apply_command(vessel.id, float(step.decision.delta_cmd), float(step.decision.n_cmd))
            decisions[vessel.id].append(step)
            if on_decision is not None:
                on_decision(step)
        reports = clock.step()
        if reports:
            reports_log.append((clock.i, reports))
            feed(reports)
        if on_step is not None:
            on_step(world.t, world)
        line.update(world.t)
    wall = time.perf_counter() - wall0
    line.update(world.t, force=True)
    line.done()
    t_axis, logs = clock.trace.finished()
    own_at = clock.goal_by[scenario.own.id]
    return RunLog(scenario, t_axis, logs, decisions, reports_log, own_at is not None, own_at,
                  clock.goal_by, wall, agents)


def decision_fields(step: AgentStep) -> dict[str, Any]:
    """A compact summary of one decision for logs and tests."""
    d = step.decision
    return {"t": step.t, "vessel": step.vessel_id, "delta_cmd": float(d.delta_cmd),
            "n_cmd": float(d.n_cmd), "mode": str(getattr(d, "mode", "")),
            "compute_time_s": float(getattr(d, "compute_time_s", math.nan))}


__all__ = ["RunLog", "decision_fields", "make_agents", "run_scenario"]
