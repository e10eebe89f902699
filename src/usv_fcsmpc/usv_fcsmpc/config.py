"""
Parameters of the FCS-MPC collision-avoidance system (Sun et al. 2018, Sect. V, Table 2) and of its
seamanlike decision mode (docs/decision-modes.md).

``mode`` chooses the cost: ``"seamanlike"`` (the default) or ``"paper"`` (eq. 17-24 as the paper writes
them). Every field the paper names has the paper's default (DESIGN.md, "Paper defaults"); the fields of
the seamanlike cost are used in that mode only and say where each idea comes from. SI units and radians
inside; the mapping loader (scenario ``cas:`` blocks) also accepts ``*_deg`` / ``*_deg_s`` spellings of
the angle fields and ``*_rpm`` / ``*_rpm_s`` spellings of the thruster-speed fields.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from usv_core.config import check_fields, config_from_mapping, param

from .errors import ConfigError

#: Hull length of the Lanxin USV [m] (Table 2 / DESIGN.md); the own-ship radius is L/2 (eq. 25).
LANXIN_LENGTH_M = 7.02
#: The decision modes (DESIGN.md, "Decision modes").
MODES = ("seamanlike", "paper")


@dataclass(frozen=True)
class FcsMpcConfig:
    """
    FCS-MPC parameters: Table 2 defaults for what the paper names, and the seamanlike mode's cost.

    Attributes
    ----------
    delta_rate_radps : float
        Change rate of the propulsion angle command, delta-dot in eq. (14) [rad/s] (5 deg/s).
    delta_step_rad : float
        Discrete propulsion angle delta_d, eq. (16) [rad] (1 deg).
    delta_max_rad : float
        Maximum propulsion angle delta_m, eq. (15) and (21) [rad] (30 deg).
    n_rate_rps2 : float
        Change rate of the thruster speed, n-dot in eq. (14) [r/s^2] (6.7).
    n_step_rps : float
        Discrete thruster speed n_d, eq. (16) [r/s] (1.7 = 100 r/min).
    n_max_rps : float
        Maximum thruster speed n_max, eq. (15) [r/s] (66.7 = 4000 r/min).
    prediction_time_s : float
        Prediction time t_p [s] (15).
    control_interval_s : float
        Control update interval Delta t, eq. (14) [s] (1).
    integration_step_s : float
        RK4 step of the model integration over the prediction [s]; must divide the prediction time.
        0.25 s: over the control set from rest, 5 and 11 m/s and propulsion angles 0, 25 and -30 deg,
        the end-point position after 15 s differs from RK4 at 0.01 s by at most 0.04 m (0.12 m at
        0.3 s; RK4 becomes unstable on the gear's -7.6 rad/s pole above ~0.36 s); the issue allows
        0.5 m. ``test_config`` checks the bound.
    safety_sample_s : float
        Interval between the predicted positions at which obstacle clearance is evaluated; between two
        samples the own ship and each target move on straight lines and the exact minimum of the
        distance over each piece is taken [s]. A multiple of ``integration_step_s``.
    distance_range_m : float
        Distance range d_r of eq. (18): obstacles farther than this do not enter do_i [m] (200).
    d_max_m : float
        d_max of eq. (18), the safety value when no obstacle is within d_r [m] (= d_r).
    safety_lookahead_m : float
        Length of the look-ahead ray along the predicted end course whose clearance to the static
        obstacles also bounds do_i (not eq. 19) [m] (= d_r; 0 gives the literal eq. 18, see the
        controller docstring for why the default is not 0).
    stand_on_extremis_tcpa_s : float
        A target in which the own ship stands on (LCS, being overtaken; Rule 17) enters f2 only in
        extremis: when 0 < TCPA <= this [s] (= t_p: the target's CPA is inside the prediction).
    weights : tuple of 5 float
        (alpha, beta, gamma, lambda, zeta) of eq. (24) (1.0, 2.0, 1.0, 0.5, 0.25).
    own_radius_m : float
        Own-ship radius R_USV of eq. (25) [m] (L/2 = 3.51).
    dcpa_max_m, tcpa_min_s : float
        Eq. (13) thresholds (300 m, 30 s) of the paper mode, which judges eq. (13) itself
        (:meth:`FcsMpc.decide`): the COLREGs layer's defaults reach further for the seamanlike mode.
    mode : str
        Decision mode: ``"seamanlike"`` (default; the cost of :mod:`usv_fcsmpc.seamanlike`) or
        ``"paper"`` (eq. 17-24 as the paper writes them, with the additions of the controller docstring).
    paper_detection_range_m : float
        Paper mode: the detection area of Table 2 [m] (500); farther targets are dropped before the
        decision, whatever the tracker passes on.
    hold_s : float
        Seamanlike: stage 1 of the two-stage prediction holds each candidate's command this long and
        then releases delta to 0 (at the rate limit) [s] (4; > 0). The closed loop
        then settles on a new course with a time constant of about hold_s + 1 s: 1 s (one interval)
        overshoots through the steering gear's lag, the whole prediction (15 s) credits every 1 deg step
        of delta with ~20 deg of course (this hull turns 1.6 deg/s at delta = 1 deg and 10 m/s), too
        coarse to hold a route.
    steady_after_s : float
        Seamanlike: stage 1 ends this long after the decision (at most prediction_time_s), when the
        released hull has steadied on the course the candidate reaches [s] (14; a multiple of
        safety_sample_s:
        a command may have to be held for reversal_hold_s, and from delta = 5 deg the release and the
        steadying take 2 s more).
    cpa_horizon_s : float
        Seamanlike: ... up to this time after the decision, and each candidate's CPA with every target is
        taken over the whole span [s] (120; >= prediction_time_s). Long enough for Rule 8: an alteration at
        TCPA 60-120 s is judged by its effect on the CPA.
    passing_distance_m : float
        Seamanlike: the clearance (centre distance minus both radii) the own ship keeps from every vessel
        at the CPA [m] (100 m = 14 hull lengths of the 7.02 m USV, 5 s at a 20 m/s head-on closing
        speed; > 0). Inside it the CPA cost rises steeply.
    passing_buffer_m : float
        Seamanlike: the steep part of the CPA cost starts this far beyond passing_distance_m, so that the
        track sailed, which departs a little from the one predicted, still keeps the passing distance [m]
        (10; >= 0).
    cpa_margin_m : float
        Seamanlike: the CPA cost falls linearly to 0 at passing_distance_m + this and stays 0 beyond
        (saturating, after MOOS-IvP's CPA utility: no reward for passing farther) [m] (50; >= 0).
    static_clearance_m : float
        Seamanlike: clearance from static obstacles beyond which the static track (stage 1 and then the
        steady course) costs nothing [m] (40; > 0). Saturating, so slowing down near an obstacle buys
        nothing.
    static_lookahead_s : float
        Seamanlike: the static track is max(safety_lookahead_m, speed x this) long [s] (20; >= 0), the
        same for every candidate, so that a fast boat sees the shore as early as a slow one.
    cruise_speed_mps : float
        Seamanlike: the speed the mission asks for [m/s]; 0 (default) is the hull's top speed at
        n_max straight ahead (11.0 m/s for Table 2). The speed-loss cost is relative to the thruster
        speed that gives it straight ahead.
    route_weight : float
        Seamanlike: weight of the course offset from the guidance course, (theta / 90 deg)^2 with theta
        the angle between the predicted end course and the line to the goal (SB-MPC, Johansen et al.
        2016; cf. the paper's f1) (3.0; >= 0).
    port_offset_factor : float
        Seamanlike: course offsets to port cost this many times more than to starboard (SB-MPC's
        asymmetric course-offset cost, Hagen et al. 2018) (1.5; >= 1).
    speed_weight : float
        Seamanlike: weight of the speed loss |1 - n_i / n_cruise| of the thruster speed ordered (above or
        below n_cruise, the thruster speed of the cruise speed; SB-MPC's speed-loss cost on the ordered
        speed) (4.0; >= 0).
    cpa_weight : float
        Seamanlike: weight of the saturating CPA cost per target (linear between passing_distance_m +
        cpa_margin_m and 0 m of clearance) (4.0; >= 0).
    close_weight : float
        Seamanlike: weight of the extra cost 1 - d / (d_p + passing_buffer_m) of a CPA clearance d
        inside the passing distance d_p and its buffer (20.0; >= 0): linear, so that every metre given
        up inside it costs the same.
    static_weight : float
        Seamanlike: weight of the static-obstacle cost ((d_s - c) / d_s)^2 of the static track's
        clearance c below static_clearance_m = d_s (30.0; >= 0; above the CPA costs: running aground is
        not traded against a later CPA).
    colregs_weight : float
        Seamanlike: weight of each COLREGs penalty: passing starboard to starboard in HO (Rule 14),
        crossing ahead of a give-way target (Rule 15), an alteration to port in HO, RCS and, under Rule
        17(c), LCS; penalties, not rewards (SB-MPC's mu_i) (6.0; >= 0).
    apparent_weight : float
        Seamanlike: weight of the penalty on an alteration that is not readily apparent (Rule 8(b)),
        1 - (alteration / readily_apparent_course)^2 or the same for the speed, whichever is smaller,
        while the own ship must act (PSB-MPC's readily-apparent thresholds, Tengesdal et al.) (3.0; >= 0).
    readily_apparent_course_rad : float
        Seamanlike: a course alteration is readily apparent from this on [rad] (30 deg, as the
        evaluator's Rule 8 and the NTNU evaluator).
    readily_apparent_speed_frac : float
        Seamanlike: ... a speed reduction from this fraction of the onset speed on (0.5).
    stand_on_weight : float
        Seamanlike: weight of the stand-on penalty (dchi / stand_on_course_rad)^2 + (dV /
        (stand_on_speed_frac V0))^2, peaked at the course and speed at the onset (MOOS-IvP
        BHV_AvdColregsV22 stand-on utility; PSB-MPC's stand-on penalty), released under Rule 17(a)(ii)
        and in extremis (5.0; >= 0).
    stand_on_course_rad : float
        Seamanlike: course deviation scale of the stand-on penalty [rad] (5 deg).
    stand_on_speed_frac : float
        Seamanlike: speed deviation scale of the stand-on penalty, a fraction of the onset speed (0.1).
    stand_on_act_tcpa_s : float
        Seamanlike, Rule 17(a)(ii): the stand-on vessel acts alone once 0 < TCPA <= this [s] (45) while
        the CPA at the present courses and speeds is still below passing_distance_m (the give-way vessel
        has not acted enough). It then keeps clear by the CPA cost, readily apparent, never to port for
        a vessel on its port side (17(c)); in extremis (stand_on_extremis_tcpa_s) every restriction goes.
    transition_weight : float
        Seamanlike: cost of a candidate that would pass a target on the other side than the last
        decision's choice (Hagen et al. 2018's transitional cost against switching sides) (2.0; >= 0).
    change_weight : float
        Seamanlike: cost of moving the propulsion angle, |delta_i - delta| / (delta_dot Dt), so that the
        command holds unless a change pays (SB-MPC's change-of-offset cost) (0.05; >= 0).
    n_change_weight : float
        Seamanlike: the same for the thruster speed, |n_i - n| / (n_dot Dt) (0.005; >= 0; small, because
        from rest a step of n buys little speed: u grows with n^2).
    reversal_hold_s : float
        Seamanlike: a candidate that would reverse the direction in which the delta (or n) command moves
        within this of the last reversal is eliminated, outside emergencies (against chattering) [s]
        (10; >= 0).
    goal_radius_m : float
        Seamanlike: a candidate whose predicted track passes this close to the goal is on its route
        (no route cost), so that the boat heads into the goal instead of circling it [m] (20, the
        bundled scenarios' goal radius; > 0).
    """

    delta_rate_radps: float = param(math.radians(5.0), "Change rate of the propulsion angle command, "
                                    "delta-dot of eq. (14)", "rad/s", minimum=0.0, exclusive_minimum=True,
                                    maximum=math.radians(90.0))
    delta_step_rad: float = param(math.radians(1.0), "Discrete propulsion angle delta_d of eq. (16)", "rad",
                                  minimum=0.0, exclusive_minimum=True, maximum=math.radians(30.0))
    delta_max_rad: float = param(math.radians(30.0), "Maximum propulsion angle delta_m of eq. (15), (21)",
                                 "rad", minimum=0.0, exclusive_minimum=True, maximum=math.radians(90.0))
    n_rate_rps2: float = param(6.7, "Change rate of the thruster speed, n-dot of eq. (14)", "r/s^2",
                               minimum=0.0, exclusive_minimum=True, maximum=1000.0)
    n_step_rps: float = param(1.7, "Discrete thruster speed n_d of eq. (16) (1.7 r/s = 100 r/min)", "r/s",
                              minimum=0.0, exclusive_minimum=True, maximum=1000.0)
    n_max_rps: float = param(4000.0 / 60.0, "Maximum thruster speed n_max of eq. (15)", "r/s", minimum=0.0,
                             exclusive_minimum=True, maximum=1000.0)
    prediction_time_s: float = param(15.0, "Prediction time t_p", "s", minimum=0.0, exclusive_minimum=True,
                                     maximum=3600.0)
    control_interval_s: float = param(1.0, "Control update interval Delta t of eq. (14)", "s", minimum=0.0,
                                      exclusive_minimum=True, maximum=60.0)
    integration_step_s: float = param(0.25, "RK4 step of the prediction; divides the prediction time", "s",
                                      minimum=0.0, exclusive_minimum=True, maximum=1.0)
    safety_sample_s: float = param(0.5, "Interval of the clearance samples over the prediction (a multiple "
                                   "of integration_step_s)", "s", minimum=0.0, exclusive_minimum=True,
                                   maximum=60.0)
    distance_range_m: float = param(200.0, "Distance range d_r of eq. (18)", "m", minimum=0.0,
                                    exclusive_minimum=True, maximum=1e5)
    d_max_m: float = param(200.0, "d_max of eq. (18): the safety value with nothing within d_r", "m",
                           minimum=0.0, exclusive_minimum=True, maximum=1e5)
    safety_lookahead_m: float = param(200.0, "Look-ahead ray along the predicted end course that also "
                                      "bounds do_i (0 = the literal eq. 18)", "m", minimum=0.0, maximum=1e5)
    stand_on_extremis_tcpa_s: float = param(15.0, "A stand-on target enters f2 only once 0 < TCPA <= this "
                                            "(Rule 17(a)(ii), (b))", "s", minimum=0.0, maximum=3600.0)
    weights: tuple[float, float, float, float, float] = param(
        (1.0, 2.0, 1.0, 0.5, 0.25), "Weights (alpha, beta, gamma, lambda, zeta) of eq. (24)", minimum=0.0,
        maximum=1e6, length=5, live=True)
    own_radius_m: float = param(LANXIN_LENGTH_M / 2.0, "Own-ship radius R_USV of eq. (25) (L/2)", "m",
                                minimum=0.0, maximum=1000.0)
    dcpa_max_m: float = param(300.0, "DCPA_max of eq. (13), when the controller assesses risk itself", "m",
                              minimum=0.0, exclusive_minimum=True, maximum=1e5)
    tcpa_min_s: float = param(30.0, "TCPA_min of eq. (13), when the controller assesses risk itself", "s",
                              minimum=0.0, exclusive_minimum=True, maximum=3600.0)
    mode: str = param("seamanlike", "Decision mode: seamanlike (the cost of usv_fcsmpc.seamanlike) or paper "
                      "(eq. 17-24 as the paper writes them)", choices=MODES, live=True)
    paper_detection_range_m: float = param(500.0, "Paper mode: the detection area of Table 2; farther "
                                           "targets are dropped before the decision", "m", minimum=0.0,
                                           exclusive_minimum=True, maximum=1e6)
    hold_s: float = param(4.0, "Seamanlike: stage 1 holds each candidate's command this long, then releases "
                          "delta to 0", "s", minimum=0.0, exclusive_minimum=True, maximum=60.0)
    steady_after_s: float = param(14.0, "Seamanlike: stage 1 ends this long after the decision, when the "
                                  "released hull has steadied (a multiple of safety_sample_s)", "s",
                                  minimum=0.0, exclusive_minimum=True, maximum=600.0)
    cpa_horizon_s: float = param(120.0, "Seamanlike: stage 2 continues the steady course to this time; each "
                                 "candidate's CPA with every target is taken over both stages", "s",
                                 minimum=0.0, exclusive_minimum=True, maximum=3600.0)
    passing_distance_m: float = param(100.0, "Seamanlike: the clearance kept from every vessel at the CPA "
                                      "(14 hull lengths)", "m", minimum=0.0, exclusive_minimum=True,
                                      maximum=1e4, live=True)
    passing_buffer_m: float = param(10.0, "Seamanlike: the steep part of the CPA cost starts this far beyond "
                                    "passing_distance_m (for the sailed track's departure from the "
                                    "predicted one)", "m", minimum=0.0, maximum=1e4, live=True)
    cpa_margin_m: float = param(50.0, "Seamanlike: the CPA cost falls to 0 at passing_distance_m + this "
                                "(saturating)", "m", minimum=0.0, maximum=1e4, live=True)
    static_clearance_m: float = param(40.0, "Seamanlike: clearance from static obstacles beyond which the "
                                      "static track costs nothing", "m", minimum=0.0, exclusive_minimum=True,
                                      maximum=1e4, live=True)
    static_lookahead_s: float = param(20.0, "Seamanlike: the static track is max(safety_lookahead_m, speed x "
                                      "this) long", "s", minimum=0.0, maximum=600.0)
    cruise_speed_mps: float = param(0.0, "Seamanlike: the speed the mission asks for; 0 = the hull's top "
                                    "speed at n_max", "m/s", minimum=0.0, maximum=50.0, live=True)
    route_weight: float = param(3.0, "Seamanlike: weight of the course offset from the guidance course "
                                "(SB-MPC)", minimum=0.0, maximum=1e6, live=True)
    port_offset_factor: float = param(1.5, "Seamanlike: course offsets to port cost this many times more "
                                      "than to starboard (Hagen et al. 2018)", minimum=1.0, maximum=100.0,
                                      live=True)
    speed_weight: float = param(4.0, "Seamanlike: weight of the speed loss of the ordered thruster speed "
                                "(SB-MPC)", minimum=0.0, maximum=1e6, live=True)
    cpa_weight: float = param(4.0, "Seamanlike: weight of the saturating CPA cost per target", minimum=0.0,
                              maximum=1e6, live=True)
    close_weight: float = param(20.0, "Seamanlike: weight of the extra cost of a CPA inside the passing "
                                "distance", minimum=0.0, maximum=1e6, live=True)
    static_weight: float = param(30.0, "Seamanlike: weight of the static-obstacle cost", minimum=0.0,
                                 maximum=1e6, live=True)
    colregs_weight: float = param(6.0, "Seamanlike: weight of each COLREGs penalty (Rules 14, 15, 17(c))",
                                  minimum=0.0, maximum=1e6, live=True)
    apparent_weight: float = param(3.0, "Seamanlike: weight of the penalty on an alteration that is not "
                                   "readily apparent (Rule 8(b), PSB-MPC)", minimum=0.0, maximum=1e6,
                                   live=True)
    readily_apparent_course_rad: float = param(math.radians(30.0), "Seamanlike: a course alteration is "
                                               "readily apparent from this on", "rad", minimum=0.0,
                                               exclusive_minimum=True, maximum=math.pi)
    readily_apparent_speed_frac: float = param(0.5, "Seamanlike: a speed reduction is readily apparent from "
                                               "this fraction of the onset speed on", minimum=0.0,
                                               exclusive_minimum=True, maximum=1.0)
    stand_on_weight: float = param(5.0, "Seamanlike: weight of the stand-on penalty, peaked at the onset "
                                   "course and speed (MOOS-IvP, PSB-MPC)", minimum=0.0, maximum=1e6,
                                   live=True)
    stand_on_course_rad: float = param(math.radians(5.0), "Seamanlike: course deviation scale of the "
                                       "stand-on penalty", "rad", minimum=0.0, exclusive_minimum=True,
                                       maximum=math.pi)
    stand_on_speed_frac: float = param(0.1, "Seamanlike: speed deviation scale of the stand-on penalty (a "
                                       "fraction of the onset speed)", minimum=0.0, exclusive_minimum=True,
                                       maximum=1.0)
    stand_on_act_tcpa_s: float = param(45.0, "Seamanlike, Rule 17(a)(ii): the stand-on vessel acts alone "
                                       "once 0 < TCPA <= this while the CPA is below passing_distance_m",
                                       "s", minimum=0.0, maximum=3600.0)
    transition_weight: float = param(2.0, "Seamanlike: cost of passing a target on the other side than the "
                                     "last decision chose (Hagen et al. 2018)", minimum=0.0, maximum=1e6,
                                     live=True)
    change_weight: float = param(0.05, "Seamanlike: cost of moving the propulsion angle command",
                                 minimum=0.0, maximum=1e6, live=True)
    n_change_weight: float = param(0.005, "Seamanlike: cost of moving the thruster speed command",
                                   minimum=0.0, maximum=1e6, live=True)
    reversal_hold_s: float = param(10.0, "Seamanlike: a candidate reversing the delta (or n) command within "
                                   "this of the last reversal is eliminated (no chattering)", "s",
                                   minimum=0.0, maximum=600.0)
    goal_radius_m: float = param(20.0, "Seamanlike: a candidate passing this close to the goal is on its "
                                 "route", "m", minimum=0.0, exclusive_minimum=True, maximum=1e5)

    def __post_init__(self) -> None:
        self.validate()

    # ------------------------------------------------------------------ derived quantities
    @property
    def prediction_steps(self) -> int:
        """Integration steps over the prediction time."""
        return round(self.prediction_time_s / self.integration_step_s)

    @property
    def safety_stride(self) -> int:
        """Integration steps between two clearance samples."""
        return round(self.safety_sample_s / self.integration_step_s)

    @property
    def steady_stride(self) -> int:
        """Clearance samples of the seamanlike stage 1: ``steady_after_s``, at most the prediction time."""
        return min(round(self.steady_after_s / self.safety_sample_s),
                   self.prediction_steps // self.safety_stride)

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first field that is malformed or out of range."""
        check_fields(self, "CAS parameter", ConfigError)
        if sum(self.weights) <= 0.0:
            raise ConfigError(f"CAS parameter 'weights' must not be all 0, got {self.weights!r}")
        for name in ("prediction_time_s", "safety_sample_s"):
            ratio = getattr(self, name) / self.integration_step_s
            if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
                raise ConfigError(f"CAS parameter {name!r} ({getattr(self, name)}) must be a whole multiple "
                                  f"of integration_step_s ({self.integration_step_s})")
        if self.prediction_steps % self.safety_stride:
            raise ConfigError(f"CAS parameter 'prediction_time_s' ({self.prediction_time_s}) must be a whole "
                              f"multiple of safety_sample_s ({self.safety_sample_s})")
        if self.prediction_steps > 100_000:
            raise ConfigError(f"prediction of {self.prediction_steps} steps is too long (> 100000)")
        ratio = self.steady_after_s / self.safety_sample_s
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise ConfigError(f"CAS parameter 'steady_after_s' ({self.steady_after_s}) must be a whole "
                              f"multiple of safety_sample_s ({self.safety_sample_s})")
        if self.cpa_horizon_s < self.prediction_time_s:
            raise ConfigError(f"CAS parameter 'cpa_horizon_s' ({self.cpa_horizon_s}) must be >= "
                              f"prediction_time_s ({self.prediction_time_s})")
        if self.port_offset_factor < 1.0:
            raise ConfigError("CAS parameter 'port_offset_factor' must be >= 1, got "
                              f"{self.port_offset_factor!r}")
        for name in ("readily_apparent_speed_frac", "stand_on_speed_frac"):
            if getattr(self, name) > 1.0:
                raise ConfigError(f"CAS parameter {name!r} must be <= 1, got {getattr(self, name)!r}")

    def replace(self, **changes: Any) -> FcsMpcConfig:
        """Return a copy with ``changes`` applied (validated)."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise ConfigError(f"unknown CAS parameter(s): {', '.join(sorted(unknown))}")
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """The parameters as a plain dict (SI units, radians)."""
        out: dict[str, Any] = dataclasses.asdict(self)
        out["weights"] = list(self.weights)
        return out

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, source: str = "<mapping>") -> FcsMpcConfig:
        """
        Build from a scenario ``cas:`` mapping; unknown keys and bad values are errors naming ``source``.

        Keys are the field names; angle fields may instead be given in degrees (``delta_step_deg``,
        ``delta_rate_deg_s``, ``delta_max_deg``) and thruster speeds in r/min (``n_step_rpm``,
        ``n_rate_rpm_s``, ``n_max_rpm``). Giving both spellings of one field is an error.
        """
        return config_from_mapping(cls, data, source, "CAS parameter", ALIASES, ConfigError)


_DEG = math.pi / 180.0
#: Scenario spellings in degrees and r/min of the angle and thruster-speed fields: (field, scale to SI).
ALIASES: dict[str, tuple[str, float]] = {
    "delta_rate_deg_s": ("delta_rate_radps", _DEG),
    "delta_step_deg": ("delta_step_rad", _DEG),
    "delta_max_deg": ("delta_max_rad", _DEG),
    "n_rate_rpm_s": ("n_rate_rps2", 1.0 / 60.0),
    "n_step_rpm": ("n_step_rps", 1.0 / 60.0),
    "n_max_rpm": ("n_max_rps", 1.0 / 60.0),
    "readily_apparent_course_deg": ("readily_apparent_course_rad", _DEG),
    "stand_on_course_deg": ("stand_on_course_rad", _DEG),
}

