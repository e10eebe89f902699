"""
The stepping order of a run, shared by the in-process loop (:mod:`usv_sim.loop`) and the sim node: one
place says what happens at each 0.1 s instant, so the two cannot drift apart.

At each instant, in this order:

1. goal checks: a pod-driven vessel inside its goal radius has arrived at this instant; a cooperative
   vessel that arrives stops deciding and keeps station where it arrived, at rest
   (:meth:`RunClock.arrivals`, :meth:`usv_sim.vessels.PodVessel.keep_station`);
2. end checks: the run ends when the own ship has arrived or the next step would pass ``duration_s``
   (:meth:`RunClock.end_reason`);
3. decisions: every pod-driven vessel on its control-interval grid (:meth:`RunClock.on_grid`) that is
   still under way decides and its command is applied at this instant (the caller does it: in process
   through its :class:`usv_cas.chain.CasAgent`, in the graph by waiting for the node's ``pod_cmd``);
4. the world steps 0.1 s (:meth:`RunClock.step`), and the new instant is recorded in the 0.1 s trace
   (:class:`Trace`) that trajectory.csv and the metrics are written from.

Frame: NED (x north, y east [m], courses clockwise from north [rad]).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from usv_core.state import PSI, STATE_SIZE, U, X, Y
from usv_core.types import TargetReport

from .scenario import Scenario
from .vessels import PodVessel
from .world import OUTPUT_STEP_S, World

#: Why a run ended (``RunClock.end_reason``).
GOAL_REACHED = "goal reached"
DURATION_REACHED = "duration reached"


@dataclass
class VesselLog:
    """
    The 0.1 s samples of one vessel (NED, SI).

    Attributes
    ----------
    id : str
    has_pod : bool
    radius_m : float
    behavior : str
    states : ndarray, shape (N, 10)
        Full model states (pod-driven vessels; for the others only x, y, psi = course, u = speed).
    course : ndarray, shape (N,)
        Course over ground [rad].
    speed : ndarray, shape (N,)
        Speed over ground [m/s].
    """

    id: str
    has_pod: bool
    radius_m: float
    behavior: str
    states: np.ndarray
    course: np.ndarray
    speed: np.ndarray

    @property
    def x(self) -> np.ndarray:
        """North positions [m]."""
        return self.states[:, X]

    @property
    def y(self) -> np.ndarray:
        """East positions [m]."""
        return self.states[:, Y]


class Trace:
    """
    The 0.1 s record of every vessel of a world, written as the run goes (preallocated to ``capacity``).

    Parameters
    ----------
    world : World
    capacity : int
        Most instants the run can have (``duration_s`` / 0.1 s + 1).
    """

    def __init__(self, world: World, capacity: int):
        self.world = world
        self.n = 0
        self.logs = {vid: VesselLog(vid, v.has_pod, v.radius_m, v.spec.behavior,
                                    np.zeros((capacity, STATE_SIZE)), np.zeros(capacity), np.zeros(capacity))
                     for vid, v in world.vessels.items()}

    def record(self) -> None:
        """Record the world's present instant as sample ``n``."""
        i = self.n
        for vid, vessel in self.world.vessels.items():
            log = self.logs[vid]
            vs = vessel.vessel_state()
            if isinstance(vessel, PodVessel):
                log.states[i] = vessel.state
            else:
                row = log.states[i]
                row[X], row[Y], row[PSI], row[U] = vs.x, vs.y, vs.course, vs.speed
            log.course[i] = vs.course
            log.speed[i] = vs.speed
        self.n += 1

    def finished(self) -> tuple[np.ndarray, dict[str, VesselLog]]:
        """The time axis [s] and the logs cut to the instants recorded."""
        for log in self.logs.values():
            log.states = log.states[:self.n]
            log.course = log.course[:self.n]
            log.speed = log.speed[:self.n]
        return np.round(np.arange(self.n) * OUTPUT_STEP_S, 9), self.logs


class RunClock:
    """
    The instants of one run and what happens at each (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
    world : World
        At t = 0; the clock records t = 0 at once.
    intervals : dict of int
        Control interval of each pod-driven vessel, in 0.1 s steps.
    """

    def __init__(self, scenario: Scenario, world: World, intervals: dict[str, int]):
        self.world = world
        self.own_id = scenario.own.id
        self.intervals = intervals
        #: Number of instants of the longest run: t = 0 ... duration_s.
        self.n_max = math.floor(scenario.duration_s / OUTPUT_STEP_S + 1e-9) + 1
        #: Index of the present instant (t = i x 0.1 s).
        self.i = 0
        #: When each pod-driven vessel reached its goal [s] (None: not yet).
        self.goal_by: dict[str, float | None] = {v.id: None for v in world.pod_vessels()}
        self.trace = Trace(world, self.n_max)
        self.trace.record()

    @property
    def t(self) -> float:
        """The present instant [s]."""
        return self.world.t

    def arrivals(self) -> list[str]:
        """Step 1: the vessels that reached their goal at this instant (cooperative ones keep station)."""
        arrived = []
        for vessel in self.world.pod_vessels():
            if self.goal_by[vessel.id] is None and vessel.in_goal():
                self.goal_by[vessel.id] = self.t
                arrived.append(vessel.id)
                if vessel.id != self.own_id:
                    vessel.keep_station()
        return arrived

    def end_reason(self) -> str | None:
        """Step 2: why the run ends at this instant, or None."""
        if self.goal_by[self.own_id] is not None:
            return GOAL_REACHED
        if self.i + 1 >= self.n_max:
            return DURATION_REACHED
        return None

    def on_grid(self, vessel_id: str) -> bool:
        """Whether this instant is on the vessel's control-interval grid."""
        return self.i % self.intervals[vessel_id] == 0

    def deciders(self) -> list[PodVessel]:
        """Step 3: the vessels that decide at this instant (on their grid, still under way)."""
        return [v for v in self.world.pod_vessels() if not v.finished and self.on_grid(v.id)]

    def step(self) -> list[TargetReport]:
        """Step 4: advance the world 0.1 s, record the new instant; the reports transmitted then."""
        reports = self.world.step()
        self.i += 1
        self.trace.record()
        return reports
