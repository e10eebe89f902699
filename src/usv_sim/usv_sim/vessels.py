"""
The vessels of a simulated world.

* :class:`PodVessel`: a podded USV on the usv_model dynamics (eq. 1-8, with the paper's disturbance,
  eq. 27, when the scenario asks), holding the last (delta, n) command between control instants.
* :class:`ConstantVelocityVessel`: a non-cooperative vessel keeping its course and speed whatever happens
  (the paper's dynamic obstacles, "special mobile vessels without obeying the rules").
The collision-avoidance agent that drives a pod-driven vessel (the own ship, and every ``behavior: cas``
vessel) is :class:`usv_cas.chain.CasAgent`.

Frame: NED (x north, y east [m], courses clockwise from north [rad]).
"""
from __future__ import annotations

import math

from usv_core.frames import course_over_ground
from usv_core.types import Goal, VesselState
from usv_model import dynamics as dyn
from usv_model.dynamics import Disturbance, PoddedUsvModel, initial_state, thruster_speed_for_surge
from usv_model.params import ModelParams

from .scenario import VesselSpec


class PodVessel:
    """
    A pod-driven vessel on the usv_model dynamics.

    Parameters
    ----------
    spec : VesselSpec
        Its scenario entry (``behavior`` ``"own"`` or ``"cas"``).
    disturbance : Disturbance
        Disturbance model of the world.
    """

    has_pod = True

    def __init__(self, spec: VesselSpec, disturbance: Disturbance):
        self.spec = spec
        self.id = spec.id
        self.radius_m = spec.radius_m
        self.goal: Goal | None = spec.goal
        self.params = spec.model or ModelParams()
        self.model = PoddedUsvModel(self.params, disturbance)
        n0 = thruster_speed_for_surge(spec.speed_mps, self.params)
        self.state = initial_state(x=spec.x, y=spec.y, psi=spec.course, u=spec.speed_mps, n=n0,
                                   params=self.params)
        self.delta_cmd = 0.0
        self.n_cmd = n0
        self.finished = False

    def apply_command(self, delta_cmd: float, n_cmd: float) -> None:
        """Hold (delta_cmd [rad], n_cmd [r/s]) from now on (the model clips them to its limits)."""
        if not (math.isfinite(delta_cmd) and math.isfinite(n_cmd)):
            raise ValueError(f"command of {self.id!r} is not finite: delta {delta_cmd}, n {n_cmd}")
        self.delta_cmd = float(delta_cmd)
        self.n_cmd = float(n_cmd)

    def keep_station(self) -> None:
        """
        Arrived (a cooperative vessel at its goal): stop deciding and keep station here, at rest, for
        the rest of the run: under the disturbance's forces an uncontrolled boat would drift or circle
        (the eq. 27 yaw moment turns it with delta = 0), and a boat at her destination holds station.
        """
        self.finished = True
        self.delta_cmd = self.n_cmd = 0.0
        for k in (dyn.U, dyn.V, dyn.R, dyn.DELTA, dyn.DELTA_DOT, dyn.DELTA_R, dyn.N):
            self.state[k] = 0.0

    def step(self, t: float, h: float) -> None:
        """Advance by one integration step ``h`` [s] from time ``t`` [s] (nothing once keeping station)."""
        if not self.finished:
            self.state = self.model.step(self.state, self.delta_cmd, self.n_cmd, t, h)

    @property
    def position(self) -> tuple[float, float]:
        """(x north, y east) [m]."""
        return float(self.state[dyn.X]), float(self.state[dyn.Y])

    @property
    def yaw_rate(self) -> float:
        """Yaw rate r [rad/s], clockwise positive."""
        return float(self.state[dyn.R])

    def vessel_state(self) -> VesselState:
        """Position, course and speed over ground (eq. 3), radius and id."""
        course, speed = course_over_ground(float(self.state[dyn.PSI]), float(self.state[dyn.U]),
                                           float(self.state[dyn.V]))
        x, y = self.position
        return VesselState(x, y, course, speed, self.radius_m, self.id)

    def in_goal(self) -> bool:
        """Whether the vessel is inside its goal radius."""
        if self.goal is None:
            return False
        x, y = self.position
        return math.hypot(x - self.goal.x, y - self.goal.y) <= self.goal.radius_m


class ConstantVelocityVessel:
    """A non-cooperative vessel that keeps its course and speed (no pod: δ and n are not defined)."""

    has_pod = False

    def __init__(self, spec: VesselSpec):
        self.spec = spec
        self.id = spec.id
        self.radius_m = spec.radius_m
        self.goal = None
        self.x = spec.x
        self.y = spec.y
        self.course = spec.course
        self.speed = spec.speed_mps
        self.finished = False
        self._vn = self.speed * math.cos(self.course)
        self._ve = self.speed * math.sin(self.course)
        self._x0, self._y0 = spec.x, spec.y
        self._t = 0.0

    def step(self, t: float, h: float) -> None:
        """Advance to ``t + h`` [s] (exactly: position = start + velocity time, no drift from summing)."""
        self._t = t + h
        self.x = self._x0 + self._vn * self._t
        self.y = self._y0 + self._ve * self._t

    @property
    def position(self) -> tuple[float, float]:
        """(x north, y east) [m]."""
        return self.x, self.y

    @property
    def yaw_rate(self) -> float:
        """Always 0 [rad/s]."""
        return 0.0

    def vessel_state(self) -> VesselState:
        """Position, course, speed, radius and id."""
        return VesselState(self.x, self.y, self.course, self.speed, self.radius_m, self.id)

    def in_goal(self) -> bool:
        """Never (no goal)."""
        return False
