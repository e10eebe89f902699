"""
The seamanlike decision mode's cost (docs/decision-modes.md): what a seaman weighs, as penalties.

Frame: NED (x north, y east, courses clockwise from north), SI units, radians. The control set of
eq. (14)-(16) and the prediction of every candidate (delta_i, n_i) with the identified model are the
paper's; what changes is how far ahead a candidate is judged and by what.

Two-stage prediction
    Stage 1 holds the candidate's propulsion angle (``hold_s`` when it turns harder than the present
    one, one control interval for the present one or one on its way back to 0, longer when the
    reversal rule below demands it), releases it to 0 and predicts with the usv_model equations
    (:func:`usv_model.dynamics.predict_released_samples`) until ``steady_after_s``, when the hull has
    steadied on the course the candidate leads to. Stage 2 continues at constant course and speed over
    ground to ``cpa_horizon_s`` (120 s), and the CPA with every target is taken over both
    (:mod:`usv_fcsmpc.seamanlike_kernels`), so that an alteration at TCPA 60-120 s is judged by what it
    does to the CPA, as Rule 8 wants.
Cost J_i, minimised over the surviving candidates (every term a penalty, none a reward)
    * route: ``route_weight`` (theta_i / 90 deg)^2, theta_i the offset of the steady course from the
      line to the goal less a 4 deg deadband, times ``port_offset_factor`` to port, and 0 when the track
      passes within ``goal_radius_m`` of the goal (SB-MPC's course offset with an asymmetric cost,
      Johansen et al. 2016, Hagen et al. 2018);
    * speed: ``speed_weight`` |1 - n_i / n_c|, n_c the thruster speed of the cruise speed straight
      ahead: the speed ordered, linear as SB-MPC's speed-loss cost k_P (1 - P) on the ordered speed
      offset P (the speed reached, which grows with n^2, would give a boat at rest almost no reason to
      start; following a slow vessel at half the thruster speed costs as much as a close pass);
    * CPA, per target not stood on: ``cpa_weight`` max(0, 1 - d / (d_p + margin)) + ``close_weight``
      max(0, 1 - d / (d_p + buffer)) of the CPA clearance d (saturating, after MOOS-IvP's CPA utility:
      passing farther than d_p + margin buys nothing, so slowing down buys nothing either; the buffer,
      ``passing_buffer_m``, allows for the sailed track's departure from the predicted one);
    * static: ``static_weight`` max(0, 1 - c / d_s)^2 of the clearance c of the static track: stage 1
      and then the steady course, ``max(safety_lookahead_m, V static_lookahead_s)`` long in all for
      every candidate (so that a slower candidate does not look safer for getting less far);
    * COLREGs, each ``colregs_weight`` x a penalty in [0, 1] (SB-MPC's mu_i, penalties not rewards):
      HO give-way: the target on the own starboard side at the CPA (a ramp over +-d_p / 2, for passes
      closer than 2 (d_p + margin)) and an alteration to port of the onset course (when that course
      was within 45 deg of the line to the goal; Rule 14); RCS give-way: crossing the target's
      fore-and-aft line ahead of it (1 at its bow, 0 from 2 (d_p + margin) ahead on; Rule 15) and an
      alteration to port; LCS stand-on acting under Rule 17(a)(ii): an alteration to port (17(c));
    * readily apparent, while the own ship must act and has not yet made a readily apparent
      alteration: ``apparent_weight`` min(1 - (dchi / 35 deg)^2, 1 - (dV / 0.5 V0)^2), both floored at 0
      (only the course in a head-on; Rule 8(b); PSB-MPC's readily-apparent thresholds, Tengesdal et
      al.; the NTNU evaluator's P_na); "must act": the CPA of the course and speed at the onset,
      continued from the present position, is below eq. (13)'s DCPA_max (``dcpa_max_m``, 300 m): a
      risk of collision by the COLREGs layer's own measure asks for action, even where the cost alone
      would let a 150-300 m pass be;
    * stand-on, until released: ``stand_on_weight`` ((dchi / 5 deg)^2 + (dV / 0.1 V0)^2), peaked at the
      course and speed at the onset (MOOS-IvP BHV_AvdColregsV22's stand-on utility; PSB-MPC's stand-on
      penalty); the target's CPA cost is left out meanwhile. Released under Rule 17(a)(ii) once
      0 < TCPA <= ``stand_on_act_tcpa_s`` while the CPA clearance at the present velocities is below
      d_p, and in extremis (Rule 17(b)) once 0 < TCPA <= ``stand_on_extremis_tcpa_s``: then only the CPA
      cost and the collision test (MOOS-IvP's in-extremis switch);
    * transitional: ``transition_weight`` for passing a target on the other side than the last
      decision chose (Hagen et al. 2018);
    * actuators: ``change_weight`` |delta_i - delta| / (delta_dot Dt) + ``n_change_weight`` |n_i - n| /
      (n_dot Dt).
Survivors
    A candidate is eliminated when its predicted track collides with an obstacle or a target within
    the prediction time (clearance <= 0) or fails eq. (19), as in the paper mode, and, against
    chattering, when it would reverse the direction in which the delta (or n) command moves within
    ``reversal_hold_s`` (10 s) of the last reversal; holding the command is always allowed. Both rules
    are lifted while a close pass is predicted within ``stand_on_extremis_tcpa_s`` (an emergency, Rule
    17(b)). When nothing survives: the candidate with the largest clearance over the prediction, then
    the lowest cost (it keeps steerage, where the paper mode's emergency stops the thruster).
Memory (:class:`SeamanlikeMemory`)
    Per target: the situation and role at its first risky assessment by the COLREGs layer, the own
    course and speed then (the onset) and whether that course was on the route, whether the own ship
    had to act and whether a readily apparent alteration was made, the stand-on releases (also while
    the own ship must give way to another target: that duty comes first), and the side chosen. Kept
    until the target is past and clear (TCPA <= 0 with a clearance of d_p + margin) or no longer
    reported, whatever the COLREGs layer's risk flag does meanwhile. Per actuator: the direction
    of the last command change and the time of the last reversal. A decision at a time not after the
    previous one starts afresh.
Sub-scores in the Decision (and usv_msgs/CasStatus)
    attainability = route cost, safety = CPA + static cost, compliance = COLREGs + readily-apparent +
    stand-on + transitional cost, stability = actuator cost, rapidity = speed cost; quality = 1 / (1 + J)
    (0 when eliminated), so the best candidate has the largest quality as in the paper mode.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from usv_core.types import Encounter, Role, Situation, VesselState

from . import seamanlike_kernels as kern
from .config import FcsMpcConfig
from .quality import Scores, wrap_pi
from .seamanlike_kernels import candidate_target_cpa, track_ends

#: Course changes of the own ship smaller than this are route keeping, not an alteration to port [rad].
PORT_TOLERANCE_RAD = math.radians(2.0)
#: An alteration to port is judged against the course at the onset only when that course was within
#: this of the line to the goal: a ship already turning onto her route is not altering for the target [rad].
ON_ROUTE_RAD = math.radians(45.0)
#: Lateral offsets at the CPA below this do not define a passing side (transitional cost) [m].
SIDE_DEADBAND_M = 1.0
#: Course offsets from the line to the goal within this cost nothing: one 1 deg step of delta moves the
#: course some 8 deg on this hull, so a finer route held by the cost would be a weave [rad].
ROUTE_DEADBAND_RAD = math.radians(4.0)
#: The readily-apparent penalty vanishes this far beyond the threshold, so that the alteration the cost
#: settles on clears the threshold instead of stopping just short of it [rad].
APPARENT_MARGIN_RAD = math.radians(5.0)
#: The same for a speed reduction (a fraction of the onset speed): the speed reached and the one an
#: evaluator measures from its own reference differ by a few per cent.
APPARENT_MARGIN_FRAC = 0.1


@dataclass
class TargetMemory:
    """What the seamanlike mode remembers of one target's encounter (module docstring)."""

    situation: Situation
    role: Role
    onset_t: float
    course0: float
    speed0: float
    port_ref: float | None = None
    must_act: bool = False
    apparent_done: bool = False
    released: bool = False
    extremis: bool = False
    side: int = 0


@dataclass
class SeamanlikeMemory:
    """The seamanlike mode's state between decisions (module docstring)."""

    last_t: float | None = None
    targets: dict[str, TargetMemory] = field(default_factory=dict)
    delta_dir: int = 0
    delta_reversal_t: float = -math.inf
    n_dir: int = 0
    n_reversal_t: float = -math.inf
    emergency: bool = False

    def reset(self) -> None:
        """Forget everything (a new run)."""
        self.last_t = None
        self.targets.clear()
        self.delta_dir = self.n_dir = 0
        self.delta_reversal_t = self.n_reversal_t = -math.inf
        self.emergency = False


@dataclass(frozen=True)
class TargetGeometry:
    """
    The two-stage CPA of every candidate with every target (shapes (c, nt)).

    Attributes
    ----------
    clearance : CPA clearance over [0, cpa_horizon_s] [m]
    time : its time after the decision [s]
    lateral : the target's offset to the own starboard at that time, along the candidate's end course [m]
    ahead : how far ahead of the target the own ship crosses its fore-and-aft line [m] (inf: never)
    near : minimum clearance over [0, prediction time] (the collision and eq. 19 tests) [m]
    """

    clearance: np.ndarray
    time: np.ndarray
    lateral: np.ndarray
    ahead: np.ndarray
    near: np.ndarray


def target_geometry(px: np.ndarray, py: np.ndarray, ts: float, end_course: np.ndarray, end_speed: np.ndarray,
                    targets: np.ndarray, horizon: float, near: float, cap: float) -> TargetGeometry:
    """
    Run :func:`usv_fcsmpc.seamanlike_kernels.candidate_target_cpa` (exact below ``cap`` [m]); the CPA
    side per candidate.
    """
    c, nt = px.shape[0], targets.shape[0]
    clear = np.empty((c, nt))
    t_cpa = np.empty((c, nt))
    lateral = np.empty((c, nt))
    ahead = np.empty((c, nt))
    near_clear = np.empty((c, nt))
    if nt:
        candidate_target_cpa(px, py, ts, end_course, end_speed, targets, horizon, near, cap, clear, t_cpa,
                             lateral, ahead, near_clear)
    return TargetGeometry(clear, t_cpa, lateral, ahead, near_clear)


def relevance_cap_m(config: FcsMpcConfig) -> float:
    """
    Clearance [m] from which no term of the cost depends on a target's CPA any more: the side and
    crossing-ahead penalties end at 2 (d_p + margin), the CPA cost at d_p + margin.
    """
    return 2.0 * (config.passing_distance_m + config.cpa_margin_m)


def straight_cpa_clearance(own_xy: tuple[float, float], course: float, speed: float, target: VesselState,
                           radius: float, horizon: float) -> float:
    """Clearance [m] at the CPA within [0, horizon] of straight, constant-velocity tracks (eq. 11-12)."""
    rx, ry = target.x - own_xy[0], target.y - own_xy[1]
    tvx, tvy = target.velocity
    wx, wy = tvx - speed * math.cos(course), tvy - speed * math.sin(course)
    ww = wx * wx + wy * wy
    tau = 0.0 if ww == 0.0 else min(max(-(rx * wx + ry * wy) / ww, 0.0), horizon)
    return math.hypot(rx + wx * tau, ry + wy * tau) - radius


def _gives_way(m: TargetMemory) -> bool:
    return m.role == Role.GIVE_WAY


def update_memory(memory: SeamanlikeMemory, t: float, own: VesselState, targets: Sequence[VesselState],
                  encounters: Sequence[Encounter], goal: tuple[float, float], config: FcsMpcConfig) -> None:
    """
    Bring the per-target memory up to the decision at ``t`` (module docstring, "Memory").

    ``own`` is the own ship's position, course and speed over ground; ``encounters`` the COLREGs layer's
    assessment at ``t``; ``goal`` (north, east) [m].
    """
    if memory.last_t is not None and t <= memory.last_t:
        memory.reset()
    memory.last_t = t
    by_id = {e.target_id: e for e in encounters}
    present = {tv.id: tv for tv in targets}
    clear_d = config.passing_distance_m + config.cpa_margin_m
    risk_d = config.dcpa_max_m - config.own_radius_m  # eq. (13)'s DCPA_max, as a clearance (TV radius aside)
    for tid in list(memory.targets):
        e = by_id.get(tid)
        if tid not in present or e is None:
            del memory.targets[tid]
            continue
        tv = present[tid]
        if e.tcpa <= 0.0 and e.range - config.own_radius_m - tv.radius >= clear_d:
            del memory.targets[tid]  # past and clear
    for e in encounters:
        if e.target_id in memory.targets or not e.risk or e.role == Role.NONE or e.target_id not in present:
            continue
        route = math.atan2(goal[1] - own.y, goal[0] - own.x)
        on_route = abs(float(wrap_pi(own.course - route))) <= ON_ROUTE_RAD
        memory.targets[e.target_id] = TargetMemory(e.situation, e.role, t, own.course, own.speed,
                                                   own.course if on_route else None)
    memory.emergency = False
    for e in encounters:
        tv = present.get(e.target_id)
        if tv is not None and 0.0 < e.tcpa <= config.stand_on_extremis_tcpa_s and \
                abs(e.dcpa) - config.own_radius_m - tv.radius < config.passing_distance_m:
            memory.emergency = True  # a close pass within the prediction: Rule 17(b) for everyone
    for tid, m in memory.targets.items():
        tv, e = present[tid], by_id[tid]
        radius = config.own_radius_m + tv.radius
        if m.role == Role.STAND_ON:
            now_clear = abs(e.dcpa) - radius
            if 0.0 < e.tcpa <= config.stand_on_extremis_tcpa_s and now_clear < config.passing_distance_m:
                m.extremis = m.released = True
            elif 0.0 < e.tcpa <= config.stand_on_act_tcpa_s and now_clear < config.passing_distance_m:
                m.released = True
        if (_gives_way(m) or (m.released and not m.extremis)) and not m.apparent_done:
            onset_cpa = straight_cpa_clearance((own.x, own.y), m.course0, m.speed0, tv, radius,
                                               config.cpa_horizon_s)
            m.must_act = m.must_act or onset_cpa < risk_d
            if m.must_act:
                dchi = abs(float(wrap_pi(own.course - m.course0)))
                slowed = 1.0 - own.speed / max(m.speed0, 0.5)
                if dchi >= config.readily_apparent_course_rad or \
                        slowed >= config.readily_apparent_speed_frac + 0.5 * APPARENT_MARGIN_FRAC:
                    m.apparent_done = True
                elif onset_cpa >= risk_d and dchi < PORT_TOLERANCE_RAD and slowed < 0.1:
                    m.must_act = False  # the need went away before the own ship did anything
    # in company, the duty to keep out of the way of one vessel comes before standing on for another:
    # a stand-on obligation is released (as under Rule 17(a)(ii), never to port for a vessel on the
    # port side) while the own ship must give way to someone else
    if any(_gives_way(m) and m.must_act for m in memory.targets.values()):
        for m in memory.targets.values():
            if m.role == Role.STAND_ON and not m.released:
                m.released = True


def release_hold_s(delta: np.ndarray, delta0: float, memory: SeamanlikeMemory, t: float,
                   config: FcsMpcConfig) -> np.ndarray:
    """
    How long stage 1 holds each propulsion angle command before releasing it to 0 [s]: ``hold_s`` for a
    command farther from 0 than the present one, one control interval for the present one or one on its
    way back to 0, or longer when the release would reverse the command's
    direction before one reversal per ``reversal_hold_s`` allows it (so that the prediction is what the
    boat will be able to do, and the same plan predicts the same course one decision later);
    :func:`usv_fcsmpc.seamanlike_kernels.release_holds`.
    """
    out = np.empty(delta.shape[0])
    cfg = config
    kern.release_holds(delta, delta0, memory.delta_dir, memory.delta_reversal_t, memory.emergency, t,
                       cfg.reversal_hold_s, cfg.hold_s, cfg.control_interval_s, cfg.steady_after_s, out)
    return out


def static_track_and_goal(px: np.ndarray, py: np.ndarray, course: np.ndarray, speed: np.ndarray,
                          track_m: float, tail_s: float, goal: tuple[float, float],
                          radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    The end (north, east) of each candidate's static track (stage-1 samples ``px``/``py`` shaped
    (c, m + 1), then the end ``course`` to ``track_m`` metres in all) and whether its two-stage track
    (stage 1, then ``tail_s`` seconds at ``course``/``speed``) passes within ``radius`` of the goal
    (:func:`usv_fcsmpc.seamanlike_kernels.track_ends`).
    """
    c = px.shape[0]
    ray_x, ray_y, on_track = np.empty(c), np.empty(c), np.empty(c, dtype=np.bool_)
    track_ends(px, py, course, speed, track_m, tail_s, goal[0], goal[1], radius, ray_x, ray_y, on_track)
    return ray_x, ray_y, on_track


@dataclass(frozen=True)
class SeamanlikeInputs:
    """Everything :func:`score_seamanlike` needs of one decision, per candidate (shapes (c,))."""

    end_x: np.ndarray
    end_y: np.ndarray
    end_course: np.ndarray
    end_speed: np.ndarray
    delta: np.ndarray
    n: np.ndarray
    delta0: float
    n0: float
    static_clearance: np.ndarray
    ray_clearance: np.ndarray
    stage1_clearance: np.ndarray
    goal_on_track: np.ndarray


def cost_coefficients(config: FcsMpcConfig) -> np.ndarray:
    """The ``C_*`` coefficient vector of :func:`usv_fcsmpc.seamanlike_kernels.candidate_costs`."""
    cfg = config
    coef = np.empty(kern.C_COUNT)
    coef[kern.C_ROUTE_WEIGHT] = cfg.route_weight
    coef[kern.C_PORT_FACTOR] = cfg.port_offset_factor
    coef[kern.C_ROUTE_DEADBAND] = ROUTE_DEADBAND_RAD
    coef[kern.C_SPEED_WEIGHT] = cfg.speed_weight
    coef[kern.C_STATIC_CLEARANCE] = cfg.static_clearance_m
    coef[kern.C_STATIC_WEIGHT] = cfg.static_weight
    coef[kern.C_PASSING] = cfg.passing_distance_m
    coef[kern.C_CPA_DISTANCE] = cfg.passing_distance_m + cfg.cpa_margin_m
    coef[kern.C_STAND_ON_WEIGHT] = cfg.stand_on_weight
    coef[kern.C_STAND_ON_COURSE] = cfg.stand_on_course_rad
    coef[kern.C_STAND_ON_SPEED_FRAC] = cfg.stand_on_speed_frac
    coef[kern.C_APPARENT_COURSE] = cfg.readily_apparent_course_rad
    coef[kern.C_PORT_TOLERANCE] = PORT_TOLERANCE_RAD
    coef[kern.C_COLREGS_WEIGHT] = cfg.colregs_weight
    coef[kern.C_APPARENT_WEIGHT] = cfg.apparent_weight
    coef[kern.C_APPARENT_COURSE_END] = cfg.readily_apparent_course_rad + APPARENT_MARGIN_RAD
    coef[kern.C_APPARENT_SLOWING] = cfg.readily_apparent_speed_frac + APPARENT_MARGIN_FRAC
    coef[kern.C_SIDE_DEADBAND] = SIDE_DEADBAND_M
    coef[kern.C_TRANSITION_WEIGHT] = cfg.transition_weight
    coef[kern.C_CHANGE_WEIGHT] = cfg.change_weight
    coef[kern.C_DELTA_STEP] = cfg.delta_rate_radps * cfg.control_interval_s
    coef[kern.C_N_CHANGE_WEIGHT] = cfg.n_change_weight
    coef[kern.C_N_STEP] = cfg.n_rate_rps2 * cfg.control_interval_s
    coef[kern.C_REVERSAL_HOLD] = cfg.reversal_hold_s
    return coef


def memory_rows(target_ids: Sequence[str], memory: SeamanlikeMemory) -> np.ndarray:
    """Each target's encounter memory as a ``MEM_*`` row of :func:`.seamanlike_kernels.candidate_costs`."""
    rows = np.zeros((len(target_ids), kern.MEM_COLUMNS))
    for j, tid in enumerate(target_ids):
        m = memory.targets.get(tid)
        if m is None:
            continue  # KIND_NONE
        row = rows[j]
        stood_on = m.role == Role.STAND_ON and not m.released
        row[kern.MEM_KIND] = kern.KIND_STAND_ON if stood_on else kern.KIND_ACTIVE
        row[kern.MEM_EXTREMIS] = float(m.extremis)
        row[kern.MEM_PORT_REF] = math.nan if m.port_ref is None else m.port_ref
        row[kern.MEM_SITUATION] = float(m.situation)
        row[kern.MEM_APPARENT] = float(m.must_act and not m.apparent_done)
        row[kern.MEM_SIDE] = float(m.side)
        row[kern.MEM_COURSE0] = m.course0
        row[kern.MEM_SPEED0] = m.speed0
    return rows


def score_seamanlike(inp: SeamanlikeInputs, t: float, goal: tuple[float, float], target_ids: Sequence[str],
                     geometry: TargetGeometry, memory: SeamanlikeMemory, config: FcsMpcConfig,
                     cruise_n: float, m11: float, d11: float) -> tuple[Scores, np.ndarray]:
    """
    The seamanlike cost of every candidate (module docstring) as :class:`Scores`, and the cost J
    (:func:`usv_fcsmpc.seamanlike_kernels.candidate_costs`).

    ``geometry`` has one column per entry of ``target_ids``; ``stage1_clearance`` is the stage-1
    clearance to every obstacle and target (the collision and eq. 19 tests); ``cruise_n`` the thruster
    speed of the cruise speed straight ahead [r/s].
    """
    cfg = config
    c = inp.end_x.shape[0]
    d_p = cfg.passing_distance_m
    clear = geometry.clearance
    d_c = d_p + cfg.cpa_margin_m
    cpa_costs = cfg.cpa_weight * np.maximum(0.0, 1.0 - clear / d_c) + cfg.close_weight * np.maximum(
        0.0, 1.0 - clear / (d_p + cfg.passing_buffer_m))
    rows = memory_rows(target_ids, memory)
    free = rows[:, kern.MEM_KIND] == kern.KIND_NONE
    # summed here, as numpy sums (pairwise): the kernel adds the rest target by target
    free_cost = cpa_costs[:, free].sum(axis=1) if free.any() else np.zeros(c)
    out = np.empty((8, c))
    eliminated = np.empty(c, dtype=np.bool_)
    kern.candidate_costs(inp.end_x, inp.end_y, inp.end_course, inp.end_speed, inp.delta, inp.n,
                         inp.static_clearance, inp.ray_clearance, inp.stage1_clearance, inp.goal_on_track,
                         cpa_costs, free_cost, clear, geometry.lateral, geometry.ahead, rows,
                         cost_coefficients(cfg), goal[0], goal[1], inp.delta0, inp.n0, cruise_n, m11, d11,
                         t, memory.delta_dir, memory.delta_reversal_t, memory.n_dir, memory.n_reversal_t,
                         memory.emergency, out, eliminated)
    route, safety, colregs, actuator, speed, d_stop, quality, cost = out
    return Scores(route, safety, colregs, actuator, speed, d_stop, eliminated, quality), cost


def remember_choice(memory: SeamanlikeMemory, t: float, delta_cmd: float, n_cmd: float, delta0: float,
                    n0: float, target_ids: Sequence[str], lateral: np.ndarray | None, chosen: int) -> None:
    """Store the chosen candidate's passing sides and the direction of each actuator change."""
    if chosen >= 0 and lateral is not None:
        for k, tid in enumerate(target_ids):
            m = memory.targets.get(tid)
            if m is not None and abs(lateral[chosen, k]) > SIDE_DEADBAND_M:
                m.side = int(np.sign(lateral[chosen, k]))
    for value, ref, attr in ((delta_cmd, delta0, "delta"), (n_cmd, n0, "n")):
        step = value - ref
        if step == 0.0:
            continue
        direction = 1 if step > 0.0 else -1
        last = getattr(memory, f"{attr}_dir")
        if last != 0 and direction != last:
            setattr(memory, f"{attr}_reversal_t", t)
        setattr(memory, f"{attr}_dir", direction)
