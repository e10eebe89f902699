"""
The finite-control-set MPC of Sun et al. 2018, Sect. V: one decision (delta_r, n) per control interval.

Frame and units: NED earth frame (x north, y east), heading psi clockwise from north, SI units,
radians; the own-ship state is usv_model's 10-vector ``[x, y, psi, u, v, r, delta, delta_dot, delta_r,
n]``. Per decision (Sect. V-A): build the control set (eq. 14-16), predict every candidate with the
usv_model kernels, score it and apply the best; an emergency manoeuvre when none survives.

Two decision modes (``FcsMpcConfig.mode``, docs/decision-modes.md): ``"seamanlike"`` (the default;
the two-stage prediction and penalty cost of :mod:`usv_fcsmpc.seamanlike`) and ``"paper"``: each
candidate's command held over the prediction time and scored by the quality function (eq. 17-24), with
the choices below. In the paper mode :meth:`FcsMpc.decide` judges eq. (13) itself with Table 2's
thresholds (the COLREGs layer's default window is wider, for the seamanlike mode), so the paper mode's
decisions are those of a chain with a Table 2 COLREGs layer. The rest of this docstring is the paper
mode's.

Choices the paper leaves open (each is a parameter or a documented rule)
------------------------------------------------------------------------
Control set, eq. (14)-(16)
    Centred on the current *commands* (delta_r, n) = state[8], state[9] -- the slew limits of eq. (14)
    act on the commands (usv_model integrates them exactly); every multiple of delta_d within
    +-delta_dot Dt and of n_d within +-n_dot Dt, plus the reachable extremes +-delta_dot Dt, +-n_dot Dt
    when they are not multiples (so the hardest deceleration is always available), clipped to eq. (15)
    and de-duplicated. Table 2 gives 11 x 9 = 99 candidates; ``Decision.candidate_count`` reports c.
    The current values are always a candidate.
Prediction
    Each candidate's command is held over the prediction time t_p (15 s) and integrated with the same
    usv_model kernels the simulator runs (classic RK4 of eq. 3, 6-8 with exact command ramps;
    :func:`usv_model.dynamics.predict_held_samples`) at ``integration_step_s`` = 0.25 s: the issue allows
    a step above 0.1 s when the end point stays within 0.5 m of RK4 at 0.01 s, and 0.25 s stays within
    0.04 m (tested). Nominal model, no disturbance (the controller does not know it).
f1, eq. (17)
    theta is the absolute angle, wrapped to [0, pi], between the predicted heading psi_p at the *end*
    of the prediction and the navigation angle from the predicted end position to the goal.
f2, eq. (18)
    do_i is the minimum clearance over the whole prediction to every static obstacle (circles expanded
    by R_USV + R_obst, eq. 25; polygons: distance to the boundary minus R_USV, negative inside) and
    every target, predicted at constant course and speed over the same times (expanded by R_USV + the
    target's radius). Between clearance samples (``safety_sample_s``, 0.5 s) the relative motion is
    taken as linear and its exact closest approach is used. Only values below d_r count; otherwise
    do_i = d_max, and d_max defaults to d_r (200 m), so f2 = min(d_r, clearance).
    *Look-ahead (an addition to the paper, ``safety_lookahead_m``, 0 switches it off):* do_i is also
    bounded by max(0, clearance of the straight continuation of the predicted end course over ground,
    ``safety_lookahead_m`` = d_r long, to the static obstacles). Without it, a minimum over the
    prediction (or the end-point distance) always grows when the boat slows down while it approaches
    anything within d_r, and with beta = 2 against zeta = 0.25 slowing beats turning: measured with the
    literal eq. (18), the boat meets a 30 m circle 300 m dead ahead (or one whose edge is 26 m clear of
    its track) by slowing to 0.5 m/s and stopping ~35 m short, never passing. The ray makes a heading
    that points at an obstacle score 0 whatever the speed, so the boat turns instead. The ray does not
    enter eq. (19) or the collision test. In the bundled ``paper-static`` scenario (30 random circles,
    400 s): with the ray (200 m) the goal is reached after 309 s, minimum clearance 45.6 m; with 100 m
    or 0 (literal) the boat crawls (average 1.2 and 1.0 m/s) and has not reached it after 400 s.
Stand-on targets
    A target whose encounter has ``risk`` and role STAND_ON (LCS, or being overtaken) is left out of f2
    until in extremis, 0 < TCPA <= ``stand_on_extremis_tcpa_s`` (15 s = t_p), so that the own ship keeps
    its course and speed (Rule 17(a)(i)) and acts alone only when the CPA is inside its prediction
    (Rule 17(a)(ii), (b)). Every other target (SF, give-way) is in f2 throughout.
Eq. (19)
    V_p is the predicted speed sqrt(u^2 + v^2) at the end of the prediction; V-dot is the model's
    deceleration at n = 0 from that speed, d11 V / m11 (eq. 6 without thrust), hence
    d_stop = m11 V / (2 d11) (1.56 s x V for the paper's hull; 0 at rest). A candidate is eliminated
    when d_stop > do_i, and also when do_i <= 0 (a predicted collision), with do_i here the clearance
    over the prediction alone (without the look-ahead ray).
f3, eq. (20)
    Active when at least one encounter has ``risk`` (eq. 13, judged by the COLREGs layer) and is HO or
    RCS; then f3 = delta_i - delta for delta_i > delta, else 0, with delta the current command delta_r.
    As written, eq. (20) rewards every further starboard step, so while the risk holds the command
    ratchets by delta_dot Dt per decision towards delta_m (the paper's Fig. 15(d) reaches 24-30 deg);
    measured in an exact head-on at 11 m/s the boat turns ~115 deg to starboard before eq. (13) clears.
f4, f5
    f4 = delta_m - |delta_i| with the candidate's command; f5 = V_p as in eq. (19).
Normalisation, eq. (23)
    Over the surviving candidates; a sub-function whose sum is 0 (e.g. f3 when inactive) contributes 0.
    All five are non-negative on survivors, so the sums are >= 0.
Selection, eq. (24)
    f_Q is maximised over the survivors; ties (relative 1e-12) go to the smallest |delta_i - delta|,
    then the smallest |n_i - n|, then the lower index. Eliminated candidates get quality 0.
Emergency
    When no candidate survives (eq. 19 eliminates all, or all collide): hardest deceleration (the
    set's lowest n) and, among those candidates, the propulsion angle with the largest clearance do_i,
    ties to the most starboard angle. ``Decision.mode`` is EMERGENCY, ``chosen`` is -1, ``reason`` says
    why and ``predicted_path`` is the emergency command's prediction.

Speed (measured on this 2-core machine, shared with other work; see ``usv-cas bench``)
--------------------------------------------------------------------------------------
* Prediction: :func:`usv_model.dynamics.predict_held_samples` -- the gear and thruster stages are
  computed once per distinct held command, the hull is integrated per candidate with the constant
  ratios of eq. (6) hoisted and the stage headings rotated instead of 8 libm calls per step; RK4 at
  0.25 s (60 steps) instead of 0.1 s (150). 99 candidates: ~0.25 ms (``predict_held`` at 0.1 s took
  3.1 ms). Only positions every ``safety_sample_s`` and the end states are kept.
* Clearances: exact closest approach per 0.5 s piece (30 pieces) instead of distances at 150 points,
  with exact branch-and-bound pruning (whole path, then 3 s runs) and nearest-first order: ~0.1 ms for
  30 circles and 3 targets, ~3 ms for 1025 candidates x (500 circles, 100 targets).
* numba ``prange`` over candidates was measured and rejected: with the default OpenMP layer a call
  costs ~8 ms of thread wake-up on this loaded machine (0.17 ms only with OMP_WAIT_POLICY=active, which
  burns both cores that the simulator and the other nodes need); the workqueue layer gave 0.52 ms for
  99 and 1.4 ms for 1025 candidates against 0.30 and 2.85 ms serial, and is not safe to call from
  several threads. Everything runs serially.
* Candidates in SIMD lanes (grouped by propulsion angle) gave no gain (the loop did not vectorise).
"""
from __future__ import annotations

import dataclasses
import enum
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from usv_colregs.config import ColregsConfig
from usv_colregs.encounter import EncounterTracker
from usv_colregs.errors import ColregsInputError
from usv_core.errors import ObstacleError
from usv_core.frames import course_over_ground
from usv_core.obstacles import Obstacle, validate_obstacles
from usv_core.types import Encounter, Role, Situation, VesselState
from usv_model.dynamics import (
    DELTA_R,
    PSI,
    STATE_SIZE,
    Disturbance,
    N,
    U,
    V,
    X,
    Y,
    predict_held_samples,
    predict_released_samples,
    simulate_held_batch,
    steady_surge_speed,
    thruster_speed_for_surge,
)
from usv_model.params import ModelParams

from .config import FcsMpcConfig
from .errors import InputError
from .obstacles import PackedObstacles, pack_obstacles
from .quality import Scores, control_set, score_candidates, select_candidate
from .safety import path_clearances
from .seamanlike import (
    SeamanlikeInputs,
    SeamanlikeMemory,
    release_hold_s,
    relevance_cap_m,
    remember_choice,
    score_seamanlike,
    static_track_and_goal,
    target_geometry,
    update_memory,
)


class Mode(enum.IntEnum):
    """Decision modes; the values equal usv_msgs/CasStatus MODE_*."""

    NORMAL = 0
    EMERGENCY = 1
    STALE_INPUT = 2  # set by the node when its inputs are too old; never by FcsMpc.step


@dataclass(frozen=True, eq=False)
class Decision:
    """
    One FCS-MPC decision.

    Attributes
    ----------
    delta_cmd, n_cmd : float
        The command to apply: propulsion angle [rad], thruster speed [r/s].
    mode : Mode
    reason : str
        Empty in NORMAL mode, else why.
    candidate_delta, candidate_n : ndarray, shape (c,)
        The control set [rad], [r/s].
    eliminated : ndarray of bool, shape (c,)
        Removed by eq. (19) or colliding.
    attainability, safety, compliance, stability, rapidity : ndarray, shape (c,)
        Raw f1..f5 of eq. (17)-(22) [rad, m, rad, rad, m/s].
    quality : ndarray, shape (c,)
        f_Q of eq. (24) (0 for eliminated candidates).
    chosen : int
        Index of the chosen candidate, -1 in EMERGENCY mode.
    predicted_path : ndarray, shape (steps + 1, 2)
        Predicted (north, east) positions of the applied command every integration step [m].
    compute_time_s : float
        Wall time of the decision [s].
    candidate_paths : ndarray, shape (c, m + 1, 2)
        Predicted (north, east) positions of every candidate every ``candidate_path_step_s`` (the
        samples eq. (18) is evaluated on) [m]; for viewers (usv_msgs/CasStatus ``path_*``).
    candidate_path_step_s : float
        Time between two samples of ``candidate_paths`` [s].
    """

    delta_cmd: float
    n_cmd: float
    mode: Mode
    reason: str
    candidate_delta: np.ndarray
    candidate_n: np.ndarray
    eliminated: np.ndarray
    attainability: np.ndarray
    safety: np.ndarray
    compliance: np.ndarray
    stability: np.ndarray
    rapidity: np.ndarray
    quality: np.ndarray
    chosen: int
    predicted_path: np.ndarray
    compute_time_s: float
    candidate_paths: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 1, 2)))
    candidate_path_step_s: float = 0.0

    @property
    def candidate_count(self) -> int:
        """Number c of candidates (eq. 16)."""
        return int(self.candidate_delta.shape[0])

    @property
    def candidates(self) -> np.ndarray:
        """The control set as rows (delta [rad], n [r/s]), shape (c, 2)."""
        return np.column_stack([self.candidate_delta, self.candidate_n])


def _finite_float(value: object, what: str) -> float:
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(out):
        raise InputError(f"{what} must be finite, got {value!r}")
    return out


#: Stand-in for an infinite score or position of a diverged prediction (absurd inputs only).
_BIG = 1e300
#: No targets, for the static-only clearance of :func:`usv_fcsmpc.safety.path_clearances`.
_NO_TARGETS = np.empty((0, 5))
#: The real-valued fields of :class:`Scores`.
_SCORE_VALUES = tuple(f.name for f in dataclasses.fields(Scores) if f.name != "eliminated")


def _finite_scores(scores: Scores, ok: np.ndarray) -> Scores:
    """Eliminate candidates whose prediction diverged (``~ok``) and replace non-finite values."""
    # one sum is finite only when every value is (an overflowing sum of finite ones takes the long way)
    total = float(np.concatenate([getattr(scores, name) for name in _SCORE_VALUES]).sum())
    if ok.all() and math.isfinite(total):
        return scores
    fixed = {name: np.nan_to_num(getattr(scores, name), nan=0.0, posinf=_BIG, neginf=-_BIG)
             for name in _SCORE_VALUES}
    eliminated = scores.eliminated | ~ok
    fixed["quality"] = np.where(eliminated, 0.0, fixed["quality"])
    return Scores(eliminated=eliminated, **fixed)


def compliance_active(encounters: Sequence[Encounter]) -> bool:
    """Eq. (20)'s condition: some encounter satisfies eq. (13) (``risk``) and is HO or RCS."""
    return any(e.risk and e.situation in (Situation.HO, Situation.RCS) for e in encounters)


def pack_targets(targets: Sequence[VesselState], own_radius: float) -> np.ndarray:
    """Targets as rows [x, y, v_north, v_east, R_target + R_USV] (eq. 25), shape (nt, 5)."""
    out = np.empty((len(targets), 5))
    for k, tv in enumerate(targets):
        vn, ve = tv.velocity
        out[k] = (tv.x, tv.y, vn, ve, tv.radius + own_radius)
    return out


class FcsMpc:
    """
    The FCS-MPC decision layer (Sect. V).

    Parameters
    ----------
    config : FcsMpcConfig, optional
        Table 2 defaults.
    model_params : ModelParams, optional
        The prediction model (paper's Lanxin USV by default).
    disturbance : Disturbance or str
        Disturbance assumed by the prediction (``"none"``: the controller does not know it).
    """

    def __init__(self, config: FcsMpcConfig | None = None, model_params: ModelParams | None = None,
                 disturbance: Disturbance | str = Disturbance.NONE) -> None:
        self.config = config or FcsMpcConfig()
        self.model_params = model_params or ModelParams()
        self.disturbance = Disturbance.parse(disturbance)
        self._p = self.model_params.to_array()
        self._packed_key: tuple[Obstacle, ...] | None = None
        self._packed: PackedObstacles = pack_obstacles(())
        self.memory = SeamanlikeMemory()
        self._paper_tracker: EncounterTracker | None = None
        top = steady_surge_speed(self.config.n_max_rps, self.model_params)
        self.cruise_speed_mps = self.config.cruise_speed_mps or top
        self.cruise_n_rps = min(thruster_speed_for_surge(self.cruise_speed_mps, self.model_params),
                                self.config.n_max_rps)

    @property
    def paper_mode(self) -> bool:
        """Whether the decision is the paper's eq. (17)-(24) (``mode: paper``)."""
        return self.config.mode == "paper"

    def reset(self) -> None:
        """Forget what earlier decisions left behind (the seamanlike memory, paper-mode encounters)."""
        self.memory.reset()
        self._paper_tracker = None

    # ------------------------------------------------------------------ prediction
    def predict(self, state: np.ndarray, t: float, delta: np.ndarray, n: np.ndarray) -> np.ndarray:
        """Full predicted states of held candidates, shape (c, steps + 1, 10) (usv_model kernels)."""
        cfg = self.config
        out = np.empty((delta.shape[0], cfg.prediction_steps + 1, STATE_SIZE))
        simulate_held_batch(state, np.ascontiguousarray(delta, dtype=np.float64),
                            np.ascontiguousarray(n, dtype=np.float64), t, cfg.integration_step_s,
                            cfg.prediction_steps, self._p, int(self.disturbance), out)
        return out

    def predict_samples(self, state: np.ndarray, t: float, delta: np.ndarray, n: np.ndarray,
                        hold_steps: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """
        Predicted positions every ``safety_sample_s`` and end states of the candidates.

        ``hold_steps`` None: each command held over the prediction time (the paper's prediction). Else
        the seamanlike stage 1: candidate i's propulsion angle is released to 0 after ``hold_steps[i]``
        integration steps, and the prediction ends at ``steady_after_s``.

        Returns
        -------
        pos : ndarray, shape (c, m + 1, 2)
            (north, east) at ``t + j safety_sample_s`` [m].
        end : ndarray, shape (c, 10)
            Full states at the end of the prediction.
        """
        cfg = self.config
        stride = cfg.safety_stride
        steps = cfg.prediction_steps if hold_steps is None else cfg.steady_stride * stride
        c = delta.shape[0]
        pos = np.empty((c, steps // stride + 1, 2))
        end = np.empty((c, STATE_SIZE))
        d = np.ascontiguousarray(delta, dtype=np.float64)
        nn = np.ascontiguousarray(n, dtype=np.float64)
        if hold_steps is None:
            predict_held_samples(state, d, nn, t, cfg.integration_step_s, steps, stride, self._p,
                                 int(self.disturbance), pos, end)
        else:
            predict_released_samples(state, d, nn, np.ascontiguousarray(hold_steps, dtype=np.int64), t,
                                     cfg.integration_step_s, steps, stride, self._p, int(self.disturbance),
                                     pos, end)
        return pos, end

    def predicted_path(self, state: np.ndarray, t: float, delta: float, n: float,
                       hold_steps: int | None = None) -> np.ndarray:
        """
        (north, east) of one command every integration step over the prediction time, shape (steps + 1,
        2) [m]: held, or released after ``hold_steps`` steps (the seamanlike stage 1).
        """
        cfg = self.config
        pos = np.empty((1, cfg.prediction_steps + 1, 2))
        end = np.empty((1, STATE_SIZE))
        hold = cfg.prediction_steps if hold_steps is None else hold_steps
        predict_released_samples(state, np.array([delta]), np.array([n]), np.array([hold], dtype=np.int64),
                                 t, cfg.integration_step_s, cfg.prediction_steps, 1, self._p,
                                 int(self.disturbance), pos, end)
        return pos[0]

    def _hold_steps(self, delta: np.ndarray, delta0: float, t: float) -> np.ndarray:
        """Seamanlike stage 1: integration steps each candidate's propulsion angle is held."""
        h = self.config.integration_step_s
        return np.maximum(np.round(release_hold_s(delta, delta0, self.memory, t, self.config) / h),
                          1.0).astype(np.int64)

    def _pack(self, obstacles: tuple[Obstacle, ...]) -> PackedObstacles:
        if self._packed_key is None or obstacles != self._packed_key:
            self._packed = pack_obstacles(obstacles)
            self._packed_key = obstacles
        return self._packed

    def clearances(self, pos: np.ndarray, end: np.ndarray, targets: np.ndarray,
                   packed: PackedObstacles) -> tuple[np.ndarray, np.ndarray]:
        """
        Clearances of the predicted paths, both capped at d_r [m].

        Parameters
        ----------
        pos : ndarray, shape (c, m + 1, 2)
            Sampled predicted positions (from :meth:`predict_samples`).
        end : ndarray, shape (c, 10)
            Predicted end states (for the look-ahead ray along the end course over ground).
        targets : ndarray, shape (nt, 5)
            From :func:`pack_targets`.
        packed : PackedObstacles

        Returns
        -------
        over_prediction : ndarray, shape (c,)
            Minimum clearance to obstacles and targets over the prediction.
        lookahead : ndarray, shape (c,)
            Minimum clearance of the look-ahead ray to the static obstacles.
        """
        cfg = self.config
        px = np.ascontiguousarray(pos[:, :, 0])
        py = np.ascontiguousarray(pos[:, :, 1])
        course = end[:, PSI] + np.arctan2(end[:, V], end[:, U])
        length = cfg.safety_lookahead_m
        ray_x = px[:, -1] + length * np.cos(course)
        ray_y = py[:, -1] + length * np.sin(course)
        out = np.empty(px.shape[0])
        out_ray = np.empty(px.shape[0])
        path_clearances(px, py, cfg.safety_sample_s, packed.circles, targets, packed.poly_xy,
                        packed.poly_start, packed.poly_bound, cfg.own_radius_m, cfg.distance_range_m, ray_x,
                        ray_y, out, out_ray)
        return out, out_ray

    # ------------------------------------------------------------------ decision
    def decide(self, state: np.ndarray, t: float, targets: Sequence[VesselState],
               obstacles: Sequence[Obstacle], goal: tuple[float, float],
               encounters: Sequence[Encounter] = ()) -> Decision:
        """
        One decision of the running chain (tracker -> COLREGs -> FCS-MPC): :meth:`step` with the inputs
        of the mode.

        Seamanlike mode: :meth:`step` as given. Paper mode: the targets are cut to the paper's detection
        area (``paper_detection_range_m``) and eq. (13) with the situation kept from the risk onset is
        judged here, by usv_colregs' EncounterTracker with Table 2's thresholds (``dcpa_max_m``,
        ``tcpa_min_s``), instead of taking the COLREGs layer's encounters: that layer's window reaches
        further for the seamanlike mode, and this keeps the paper mode's decisions exactly as with a
        COLREGs layer set to Table 2. Same arguments and result as :meth:`step`.
        """
        if not self.paper_mode:
            return self.step(state, t, targets, obstacles, goal, encounters)
        s, t, tgt, _, _, _ = self._check_inputs(state, t, targets, obstacles, goal, encounters)
        cfg = self.config
        x, y = float(s[X]), float(s[Y])
        course, speed = course_over_ground(float(s[PSI]), float(s[U]), float(s[V]))
        own = VesselState(x, y, course, speed, cfg.own_radius_m)
        near = [tv for tv in tgt if math.hypot(tv.x - x, tv.y - y) <= cfg.paper_detection_range_m]
        if self._paper_tracker is None:
            self._paper_tracker = EncounterTracker(ColregsConfig.paper(
                dcpa_max_m=cfg.dcpa_max_m, tcpa_min_s=cfg.tcpa_min_s,
                detection_range_m=cfg.paper_detection_range_m))
        try:
            paper_encounters = self._paper_tracker.assess(own, near, t)
        except ColregsInputError as exc:  # e.g. two targets with one id
            raise InputError(f"paper-mode assessment: {exc}") from exc
        return self.step(state, t, near, obstacles, goal, paper_encounters)

    def step(self, state: np.ndarray, t: float, targets: Sequence[VesselState],
             obstacles: Sequence[Obstacle], goal: tuple[float, float],
             encounters: Sequence[Encounter] = ()) -> Decision:
        """
        Decide the command for the next control interval.

        Parameters
        ----------
        state : ndarray, shape (10,)
            Own-ship state (usv_model layout, NED, SI).
        t : float
            Time of the state [s].
        targets : sequence of VesselState
            Other vessels at time ``t`` (NED, course clockwise from north).
        obstacles : sequence of CircleObstacle / PolygonObstacle
            Static obstacles.
        goal : (float, float)
            Goal (north, east) [m].
        encounters : sequence of Encounter
            The COLREGs layer's assessment at ``t`` (eq. 13 risk and situation; eq. 20).

        Raises
        ------
        InputError
            When an input is malformed or not finite (names which).
        """
        t_start = time.perf_counter()
        s, t, tgt, obs, goal_xy, enc = self._check_inputs(state, t, targets, obstacles, goal, encounters)
        cfg = self.config
        delta0 = min(max(float(s[DELTA_R]), -cfg.delta_max_rad), cfg.delta_max_rad)
        n0 = min(max(float(s[N]), 0.0), cfg.n_max_rps)
        delta, n = control_set(delta0, n0, cfg)
        hold = None
        if not self.paper_mode:
            course, own_speed = course_over_ground(float(s[PSI]), float(s[U]), float(s[V]))
            own = VesselState(float(s[X]), float(s[Y]), course, own_speed, cfg.own_radius_m)
            update_memory(self.memory, t, own, tgt, enc, goal_xy, cfg)
            hold = self._hold_steps(delta, delta0, t)
        with np.errstate(all="ignore"):  # absurd (finite) inputs may overflow; handled below, never NaN
            pos, end = self.predict_samples(s, t, delta, n, hold)
            ok = np.isfinite(pos).all(axis=(1, 2)) & np.isfinite(end).all(axis=1)
            if not ok.all():
                pos = np.where(ok[:, None, None], pos, s[X:Y + 1])
                end = np.where(ok[:, None], end, s)
            speed = np.hypot(end[:, U], end[:, V])
            if self.paper_mode:
                safety_targets = [tv for tv in tgt if tv.id not in self._stand_on_ids(enc)]
                clear, ahead = self.clearances(pos, end, pack_targets(safety_targets, cfg.own_radius_m),
                                               self._pack(obs))
                scores = _finite_scores(score_candidates(
                    end[:, X], end[:, Y], end[:, PSI], speed, clear, ahead, delta, delta0,
                    compliance_active(enc), goal_xy, cfg, self.model_params.m11, self.model_params.d11), ok)
                lateral = None
                clearance = scores.safety
            else:
                scores, lateral, clearance, cost = self._score_seamanlike(s, t, pos, end, speed, ok, delta, n,
                                                                          delta0, n0, tgt, obs, goal_xy)
        chosen = select_candidate(scores, delta, n, delta0, n0)
        if chosen >= 0:
            mode, reason, applied = Mode.NORMAL, "", chosen
        else:
            if self.paper_mode:
                applied = self._emergency_index(scores, delta, n)
            else:
                applied = self._seamanlike_emergency_index(clearance, cost, ok)
            mode = Mode.EMERGENCY
            if not ok.any():
                reason = "the prediction diverged for every candidate (state outside the model's range)"
            elif np.all(clearance <= 0.0):
                reason = "every candidate collides within the prediction"
            else:
                reason = "no candidate survives the stop-distance test, eq. (19)"
        if not self.paper_mode:
            remember_choice(self.memory, t, float(delta[applied]), float(n[applied]), delta0, n0,
                            [tv.id for tv in tgt], lateral, chosen)
        with np.errstate(all="ignore"):
            path = np.nan_to_num(self.predicted_path(s, t, float(delta[applied]), float(n[applied]),
                                                     None if hold is None else int(hold[applied])),
                                 nan=0.0, posinf=_BIG, neginf=-_BIG)
        return self._decision(float(delta[applied]), float(n[applied]), mode, reason, delta, n, scores,
                              chosen, path, t_start, pos, cfg.safety_sample_s)

    def _score_seamanlike(self, s: np.ndarray, t: float, pos: np.ndarray, end: np.ndarray, speed: np.ndarray,
                          ok: np.ndarray, delta: np.ndarray, n: np.ndarray, delta0: float, n0: float,
                          targets: tuple[VesselState, ...], obstacles: tuple[Obstacle, ...],
                          goal: tuple[float, float]) -> tuple[Scores, np.ndarray, np.ndarray, np.ndarray]:
        """
        The seamanlike cost (:mod:`usv_fcsmpc.seamanlike`) of stage-1 predictions ``pos``/``end`` (the
        memory is up to date): the scores, the CPA sides, the clearance over the prediction and the cost
        of every candidate.
        """
        cfg = self.config
        course = end[:, PSI] + np.arctan2(end[:, V], end[:, U])
        # the static track: stage 1, then the steady course to one length for every candidate, so that
        # a slower candidate does not look safer for getting less far
        track = max(cfg.safety_lookahead_m, float(np.hypot(s[U], s[V])) * cfg.static_lookahead_s)
        packed = self._pack(obstacles)
        px, py = np.ascontiguousarray(pos[:, :, 0]), np.ascontiguousarray(pos[:, :, 1])
        tail = cfg.cpa_horizon_s - cfg.steady_stride * cfg.safety_sample_s
        ray_x, ray_y, on_track = static_track_and_goal(px, py, course, speed, track, tail, goal,
                                                       cfg.goal_radius_m)
        static = np.empty(px.shape[0])
        ray_clear = np.empty(px.shape[0])
        path_clearances(px, py, cfg.safety_sample_s, packed.circles, _NO_TARGETS, packed.poly_xy,
                        packed.poly_start, packed.poly_bound, cfg.own_radius_m, cfg.distance_range_m, ray_x,
                        ray_y, static, ray_clear)
        geo = target_geometry(px, py, cfg.safety_sample_s, course, speed,
                              pack_targets(targets, cfg.own_radius_m), cfg.cpa_horizon_s,
                              cfg.prediction_time_s, relevance_cap_m(cfg))
        stage1 = np.minimum(static, geo.near.min(axis=1)) if targets else static
        inp = SeamanlikeInputs(px[:, -1], py[:, -1], course, speed, delta, n, delta0, n0, static, ray_clear,
                               stage1, on_track)
        scores, cost = score_seamanlike(inp, t, goal, [tv.id for tv in targets], geo, self.memory, cfg,
                                        self.cruise_n_rps, self.model_params.m11, self.model_params.d11)
        finite_cost = cost if np.isfinite(cost).all() else np.nan_to_num(cost, nan=_BIG, posinf=_BIG)
        return _finite_scores(scores, ok), geo.lateral, stage1, finite_cost

    def _stand_on_ids(self, encounters: tuple[Encounter, ...]) -> set[str]:
        """Targets the own ship stands on for (Rule 17(a)(i)) and that are not yet in extremis."""
        limit = self.config.stand_on_extremis_tcpa_s
        return {e.target_id for e in encounters
                if e.risk and e.role == Role.STAND_ON and not (0.0 < e.tcpa <= limit)}

    @staticmethod
    def _seamanlike_emergency_index(clearance: np.ndarray, cost: np.ndarray, ok: np.ndarray) -> int:
        """Seamanlike emergency: the largest clearance over the prediction, then the lowest cost."""
        c = np.where(ok, clearance, -np.inf)
        best = np.flatnonzero(c >= np.max(c) - 1e-9)
        return int(best[np.argmin(cost[best])])

    @staticmethod
    def _emergency_index(scores: Scores, delta: np.ndarray, n: np.ndarray) -> int:
        slowest = np.flatnonzero(n == n.min())
        best = np.max(scores.safety[slowest])
        near = slowest[scores.safety[slowest] >= best - 1e-9]
        return int(near[np.argmax(delta[near])])

    @staticmethod
    def _decision(delta_cmd: float, n_cmd: float, mode: Mode, reason: str, delta: np.ndarray, n: np.ndarray,
                  scores: Scores, chosen: int, path: np.ndarray, t_start: float, paths: np.ndarray,
                  path_step_s: float) -> Decision:
        return Decision(delta_cmd, n_cmd, mode, reason, delta, n, scores.eliminated, scores.attainability,
                        scores.safety, scores.compliance, scores.stability, scores.rapidity, scores.quality,
                        chosen, path, time.perf_counter() - t_start, paths, path_step_s)

    @staticmethod
    def _check_inputs(state: np.ndarray, t: float, targets: Sequence[VesselState],
                      obstacles: Sequence[Obstacle], goal: tuple[float, float],
                      encounters: Sequence[Encounter]):
        try:
            s = np.array(state, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"state must be {STATE_SIZE} numbers") from None
        if s.shape != (STATE_SIZE,):
            raise InputError(f"state must have shape ({STATE_SIZE},), got {s.shape}")
        if not np.all(np.isfinite(s)):
            bad = [i for i in range(STATE_SIZE) if not math.isfinite(s[i])]
            raise InputError(f"state entries {bad} are not finite")
        t = _finite_float(t, "t")
        try:
            gx, gy = goal
        except (TypeError, ValueError):
            raise InputError(f"goal must be (north, east), got {goal!r}") from None
        goal_xy = (_finite_float(gx, "goal north"), _finite_float(gy, "goal east"))
        tgt = tuple(targets)
        for k, tv in enumerate(tgt):
            if not isinstance(tv, VesselState):
                raise InputError(f"targets[{k}] must be a VesselState, got {type(tv).__name__}")
            for name in ("x", "y", "course", "speed", "radius"):
                _finite_float(getattr(tv, name), f"targets[{k}] ({tv.id!r}) {name}")
            if tv.radius < 0.0:
                raise InputError(f"targets[{k}] ({tv.id!r}) radius must be >= 0, got {tv.radius!r}")
        try:
            obs = validate_obstacles(obstacles)
        except ObstacleError as exc:
            raise InputError(str(exc)) from exc
        enc = tuple(encounters)
        for k, e in enumerate(enc):
            if not isinstance(e, Encounter):
                raise InputError(f"encounters[{k}] must be an Encounter, got {type(e).__name__}")
        return s, t, tgt, obs, goal_xy, enc
