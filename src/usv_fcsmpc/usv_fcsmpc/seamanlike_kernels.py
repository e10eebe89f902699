"""
Compiled kernel of the seamanlike mode's two-stage prediction (:mod:`usv_fcsmpc.seamanlike`).

Frame: NED, x north, y east [m], SI. Stage 1 is each candidate's prediction with the usv_model kernels
(:func:`usv_model.dynamics.predict_released_samples`: its command held for a while and then released,
until the hull has steadied); :func:`candidate_target_cpa` adds stage 2, the continuation of the
steadied state at constant course and speed over ground up to the CPA horizon, and takes each
candidate's CPA with every target: stage-1 positions every ``ts`` seconds are joined by straight pieces
(as in :mod:`usv_fcsmpc.safety`), and every target moves at constant velocity (the paper's CPA
assumption, eq. 11-12), so on each piece and on stage 2 the relative motion is linear and its closest
approach is exact.

Per (candidate, target) the kernel returns the minimum clearance over the whole span (centre distance
minus R_own + R_target, eq. 25), its time, the target's position relative to the own ship then, and
how far ahead of the target the own ship crosses its fore-and-aft line within the span, if it does
(Rule 15's "crossing ahead"; a target at rest has no fore-and-aft line and never counts).
"""
from __future__ import annotations

import math

import numpy as np

from usv_core.types import Situation
from usv_model._jit import njit

from .safety import path_bounding_circle, point_segment_distance

#: Targets slower than this have no meaningful fore-and-aft line for "crossing ahead" [m/s].
MIN_TARGET_SPEED_MPS = 0.2


@njit(inline="always")
def _closest_squared(ax: float, ay: float, bx: float, by: float) -> tuple[float, float]:
    """
    Closest approach of the origin to the segment a-b: (squared distance, fraction along the segment).
    The ends are taken without a division: along most pieces of a track the distance only grows or
    only shrinks.
    """
    ex = bx - ax
    ey = by - ay
    dot = ax * ex + ay * ey
    if dot >= 0.0:
        return ax * ax + ay * ay, 0.0
    ee = ex * ex + ey * ey
    if -dot >= ee:
        return bx * bx + by * by, 1.0
    s = -dot / ee
    dx = ax + s * ex
    dy = ay + s * ey
    return dx * dx + dy * dy, s


@njit(inline="always")
def _closest(ax: float, ay: float, bx: float, by: float) -> tuple[float, float]:
    """Closest approach of the origin to the segment a-b: (distance, fraction along the segment)."""
    d2, s = _closest_squared(ax, ay, bx, by)
    return math.sqrt(d2), s


@njit
def candidate_target_cpa(px: np.ndarray, py: np.ndarray, ts: float, end_course: np.ndarray,
                         end_speed: np.ndarray, targets: np.ndarray, horizon: float, near: float, cap: float,
                         out_clear: np.ndarray, out_t: np.ndarray, out_lateral: np.ndarray,
                         out_ahead: np.ndarray, out_near: np.ndarray) -> None:
    """
    CPA of every candidate with every target over the two-stage prediction.

    Parameters
    ----------
    px, py : ndarray, shape (c, m + 1)
        Stage 1: north and east positions at times ``j * ts`` after the decision [m].
    ts : float
        Sample interval [s]; stage 1 ends at ``m * ts``.
    end_course, end_speed : ndarray, shape (c,)
        Stage 2: the course [rad] and speed [m/s] over ground from the end of stage 1 on, held to
        ``horizon``.
    targets : ndarray, shape (nt, 5)
        Targets at the decision time [x, y, v_north, v_east, R_target + R_USV] (SI).
    horizon : float
        End of stage 2 after the decision [s] (>= m * ts).
    near : float
        End of the span of ``out_near`` [s] (>= m * ts).
    cap : float
        The results are exact where the clearance is below ``cap`` [m]; a target whose stage-1 track is
        ``cap`` or more from a candidate's stage-1 path (bounding-circle test) is judged on stage 2 only,
        its stage-1 clearance taken as that bound, and a crossing of its fore-and-aft line on stage 1
        (then at least ``cap`` ahead) is not looked for.
    out_clear : ndarray, shape (c, nt)
        Receives the minimum clearance over [0, horizon] [m] (negative: overlapping).
    out_t : ndarray, shape (c, nt)
        Receives its time after the decision [s].
    out_lateral : ndarray, shape (c, nt)
        Receives the target's offset to the own starboard at that time, across the candidate's end
        course [m] (negative: to port).
    out_ahead : ndarray, shape (c, nt)
        Receives the least distance ahead of the target's bow at which the own ship crosses its
        fore-and-aft line in [0, horizon] [m] (inf: never ahead of it).
    out_near : ndarray, shape (c, nt)
        Receives the minimum clearance over [0, near] [m] (the collision and eq. 19 tests).
    """
    c = px.shape[0]
    m1 = px.shape[1]
    nt = targets.shape[0]
    t_end = ts * (m1 - 1)
    tail = max(horizon - t_end, 0.0)
    near_tail = min(max(near - t_end, 0.0), tail)
    for i in range(c):
        bcx, bcy, rho = path_bounding_circle(px, py, i)
        cos_c = math.cos(end_course[i])
        sin_c = math.sin(end_course[i])
        end_vx = end_speed[i] * cos_c
        end_vy = end_speed[i] * sin_c
        # the longest stage-1 step: a piece of the relative track is at most this plus the target's
        # step long, so a piece starting farther than that beyond the best distance cannot improve it
        step2 = 0.0
        for j in range(m1 - 1):
            ex = px[i, j + 1] - px[i, j]
            ey = py[i, j + 1] - py[i, j]
            step2 = max(step2, ex * ex + ey * ey)
        own_step = math.sqrt(step2)
        for k in range(nt):
            tx = targets[k, 0]
            ty = targets[k, 1]
            vx = targets[k, 2]
            vy = targets[k, 3]
            rr = targets[k, 4]
            speed = math.sqrt(vx * vx + vy * vy)
            has_line = speed >= MIN_TARGET_SPEED_MPS
            ux = vx / speed if has_line else 1.0
            uy = vy / speed if has_line else 0.0
            # own relative to target: d = p_own - p_target; along the target's bow u, lateral to starboard
            ax = px[i, 0] - tx
            ay = py[i, 0] - ty
            best = math.sqrt(ax * ax + ay * ay)
            best_t = 0.0
            best_x = ax
            best_y = ay
            lat0 = -ax * uy + ay * ux
            ahead = math.inf
            bound = point_segment_distance(bcx, bcy, tx, ty, tx + vx * t_end, ty + vy * t_end) - rho
            far = bound - rr >= cap
            if far:  # stage 1 cannot come within cap: start stage 2 from the end of stage 1
                ax = px[i, m1 - 1] - (tx + vx * t_end)
                ay = py[i, m1 - 1] - (ty + vy * t_end)
                best = max(bound, 0.0)
                best_t = t_end
                best_x = ax
                best_y = ay
                lat0 = -ax * uy + ay * ux
            piece = own_step + speed * ts
            relevant = cap + rr  # centre distance below which the results must be exact
            for j in range(0 if far else m1 - 1):
                t1 = ts * (j + 1)
                bx = px[i, j + 1] - (tx + vx * t1)
                by = py[i, j + 1] - (ty + vy * t1)
                reach = min(best, relevant) + piece
                if ax * ax + ay * ay <= reach * reach:  # else the piece stays farther than best (or cap)
                    d2, s = _closest_squared(ax, ay, bx, by)
                    if d2 < best * best:
                        best = math.sqrt(d2)
                        best_t = ts * (j + s)
                        best_x = ax + s * (bx - ax)
                        best_y = ay + s * (by - ay)
                lat1 = -bx * uy + by * ux
                if has_line and (lat0 > 0.0) != (lat1 > 0.0) and lat1 != lat0:
                    f = lat0 / (lat0 - lat1)
                    along = (ax + f * (bx - ax)) * ux + (ay + f * (by - ay)) * uy
                    if 0.0 < along < ahead:
                        ahead = along
                lat0 = lat1
                ax = bx
                ay = by
            # stage 2: linear relative motion from (ax, ay) with velocity w over [0, tail]
            wx = end_vx - vx
            wy = end_vy - vy
            ww = wx * wx + wy * wy
            tau_free = 0.0 if ww == 0.0 else -(ax * wx + ay * wy) / ww
            tau = min(max(tau_free, 0.0), tail)
            tau_near = min(max(tau_free, 0.0), near_tail)
            dnx = ax + wx * tau_near
            dny = ay + wy * tau_near
            out_near[i, k] = min(best, math.sqrt(dnx * dnx + dny * dny)) - rr
            cx = ax + wx * tau
            cy = ay + wy * tau
            d = math.sqrt(cx * cx + cy * cy)
            if d < best:
                best = d
                best_t = t_end + tau
                best_x = cx
                best_y = cy
            if has_line:
                lw = -wx * uy + wy * ux
                if lw != 0.0:
                    tc = -lat0 / lw
                    if 0.0 < tc <= tail:
                        along = (ax + wx * tc) * ux + (ay + wy * tc) * uy
                        if 0.0 < along < ahead:
                            ahead = along
            out_clear[i, k] = best - rr
            out_t[i, k] = best_t
            out_lateral[i, k] = best_x * sin_c - best_y * cos_c  # (target - own) across the end course
            out_ahead[i, k] = ahead


@njit
def track_ends(px: np.ndarray, py: np.ndarray, end_course: np.ndarray, end_speed: np.ndarray, track_m: float,
               tail_s: float, gx: float, gy: float, goal_radius: float, out_ray_x: np.ndarray,
               out_ray_y: np.ndarray, out_on_track: np.ndarray) -> None:
    """
    Where each candidate's static track ends, and whether its two-stage track passes the goal.

    Parameters
    ----------
    px, py : ndarray, shape (c, m + 1)
        Stage-1 positions [m].
    end_course, end_speed : ndarray, shape (c,)
        Course [rad] and speed [m/s] over ground at the end of stage 1.
    track_m : float
        Length of every candidate's static track [m]: stage 1, then the end course for what is left.
    tail_s : float
        Duration of stage 2 [s] (the goal test).
    gx, gy : float
        Goal (north, east) [m].
    goal_radius : float
        The track "passes the goal" within this distance of it [m].
    out_ray_x, out_ray_y : ndarray, shape (c,)
        Receive the end of the static track (the look-ahead ray runs from the end of stage 1 to it).
    out_on_track : ndarray of bool, shape (c,)
        Receives whether stage 1 or stage 2 passes within ``goal_radius`` of the goal.
    """
    c = px.shape[0]
    m1 = px.shape[1]
    for i in range(c):
        length = 0.0
        near = math.inf
        for j in range(m1 - 1):
            ex = px[i, j + 1] - px[i, j]
            ey = py[i, j + 1] - py[i, j]
            length += math.sqrt(ex * ex + ey * ey)
            d, _ = _closest(px[i, j] - gx, py[i, j] - gy, px[i, j + 1] - gx, py[i, j + 1] - gy)
            near = min(near, d)
        cos_c = math.cos(end_course[i])
        sin_c = math.sin(end_course[i])
        ray = max(track_m - length, 0.0)
        out_ray_x[i] = px[i, m1 - 1] + ray * cos_c
        out_ray_y[i] = py[i, m1 - 1] + ray * sin_c
        run = end_speed[i] * tail_s
        bx = px[i, m1 - 1] - gx
        by = py[i, m1 - 1] - gy
        d, _ = _closest(bx, by, bx + run * cos_c, by + run * sin_c)
        out_on_track[i] = min(near, d) <= goal_radius


# Columns of the per-target memory rows of :func:`candidate_costs` (one row per target).
#: 0: not remembered (no encounter role), 1: stood on (not released), 2: any other remembered role.
MEM_KIND = 0
MEM_EXTREMIS = 1      # 1.0 in extremis (Rule 17(b)): the CPA cost and the collision test only
MEM_PORT_REF = 2      # the onset course an alteration to port is judged against [rad]; NaN: none
MEM_SITUATION = 3     # usv_core.types.Situation value
MEM_APPARENT = 4      # 1.0 while the own ship must act and has not made a readily apparent alteration
MEM_SIDE = 5          # the side chosen last (+1 target to starboard, -1 to port, 0 none)
MEM_COURSE0 = 6       # own course at the onset [rad]
MEM_SPEED0 = 7        # own speed at the onset [m/s]
MEM_COLUMNS = 8
KIND_NONE = 0.0
KIND_STAND_ON = 1.0
KIND_ACTIVE = 2.0
_HO = float(Situation.HO)
_LCS = float(Situation.LCS)
_RCS = float(Situation.RCS)

# Entries of the coefficient vector of :func:`candidate_costs` (made by
# :func:`usv_fcsmpc.seamanlike.cost_coefficients`).
C_ROUTE_WEIGHT = 0
C_PORT_FACTOR = 1
C_ROUTE_DEADBAND = 2
C_SPEED_WEIGHT = 3
C_STATIC_CLEARANCE = 4
C_STATIC_WEIGHT = 5
C_PASSING = 6             # d_p [m]
C_CPA_DISTANCE = 7        # d_p + margin [m]
C_STAND_ON_WEIGHT = 8
C_STAND_ON_COURSE = 9
C_STAND_ON_SPEED_FRAC = 10
C_APPARENT_COURSE = 11    # readily apparent course change [rad]
C_PORT_TOLERANCE = 12
C_COLREGS_WEIGHT = 13
C_APPARENT_WEIGHT = 14
C_APPARENT_COURSE_END = 15  # readily apparent course change + margin [rad]
C_APPARENT_SLOWING = 16     # readily apparent speed reduction + margin (fraction of the onset speed)
C_SIDE_DEADBAND = 17
C_TRANSITION_WEIGHT = 18
C_CHANGE_WEIGHT = 19
C_DELTA_STEP = 20         # delta_dot Dt [rad]
C_N_CHANGE_WEIGHT = 21
C_N_STEP = 22             # n_dot Dt [r/s]
C_REVERSAL_HOLD = 23      # [s]
C_COUNT = 24


@njit(inline="always")
def _wrap_pi(a: float) -> float:
    """Wrap an angle to [-pi, pi) (the arithmetic of :func:`usv_fcsmpc.quality.wrap_pi`)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(inline="always")
def _clip01(a: float) -> float:
    return min(max(a, 0.0), 1.0)


@njit(inline="always")
def _sign(a: float) -> float:
    """-1, 0 or 1 (np.sign of a number)."""
    return 0.0 if a == 0.0 else (1.0 if a > 0.0 else -1.0)


@njit(inline="always")
def reverses(value: float, value0: float, last_dir: int) -> bool:
    """Whether commanding ``value`` after ``value0`` reverses the direction the command last moved in."""
    step = _sign(value - value0)
    return step != 0.0 and last_dir != 0 and step != last_dir


@njit(inline="always")
def reversal_allowed(value: float, value0: float, last_dir: int, last_reversal_t: float, t: float,
                     hold_s: float) -> bool:
    """Whether commanding ``value`` keeps to one reversal per ``hold_s`` (holding is always allowed)."""
    return not reverses(value, value0, last_dir) or t - last_reversal_t >= hold_s


@njit
def release_holds(delta: np.ndarray, delta0: float, delta_dir: int, delta_reversal_t: float, emergency: bool,
                  t: float, reversal_hold_s: float, hold_s: float, interval_s: float, steady_after_s: float,
                  out_s: np.ndarray) -> None:
    """
    How long stage 1 holds each propulsion angle command ``delta`` before releasing it to 0 [s]
    (:func:`usv_fcsmpc.seamanlike.release_hold_s`): ``hold_s`` for a command farther from 0 than the
    present one ``delta0``, ``interval_s`` for the present one or one on its way back to 0, and at
    least until a release that reverses the command's direction is allowed (not in an emergency);
    at most ``steady_after_s``.
    """
    for i in range(delta.shape[0]):
        d = delta[i]
        step = _sign(d - delta0)
        dir_after = step if step != 0.0 else float(delta_dir)
        release = _sign(-d)
        wait = 0.0
        if release != 0.0 and dir_after != 0.0 and release != dir_after and not emergency:
            allowed_at = (t if reverses(d, delta0, delta_dir) else delta_reversal_t) + reversal_hold_s
            wait = max(allowed_at - t, 0.0)
        held = hold_s if abs(d) > abs(delta0) + 1e-12 else interval_s
        out_s[i] = min(max(held, wait), steady_after_s)


@njit(error_model="numpy")
def candidate_costs(end_x: np.ndarray, end_y: np.ndarray, end_course: np.ndarray, end_speed: np.ndarray,
                    delta: np.ndarray, n: np.ndarray, static_clearance: np.ndarray, ray_clearance: np.ndarray,
                    stage1_clearance: np.ndarray, goal_on_track: np.ndarray, cpa_costs: np.ndarray,
                    free_cpa_cost: np.ndarray, clear: np.ndarray, lateral: np.ndarray, ahead: np.ndarray,
                    memory: np.ndarray, coef: np.ndarray, goal_x: float, goal_y: float, delta0: float,
                    n0: float, cruise_n: float, m11: float, d11: float, t: float, delta_dir: int,
                    delta_reversal_t: float, n_dir: int, n_reversal_t: float, emergency: bool,
                    out: np.ndarray, out_eliminated: np.ndarray) -> None:
    """
    The seamanlike cost J of every candidate (the terms of :mod:`usv_fcsmpc.seamanlike`'s docstring).

    Per candidate ``i`` (arrays shaped (c,)): the end of stage 1 (position, course and speed over
    ground), the command (delta, n), the clearances of the static track, its look-ahead ray and stage 1,
    whether the track passes the goal. Per (candidate, target) (shape (c, nt)): the CPA cost, the CPA
    clearance, lateral offset and crossing-ahead distance (:func:`candidate_target_cpa`);
    ``free_cpa_cost`` (c,) is the CPA cost summed over the targets with no encounter role. ``memory``
    (nt, MEM_COLUMNS) holds each target's encounter memory (the ``MEM_*`` columns), ``coef`` the
    ``C_*`` coefficients. ``out`` (8, c) receives the route, safety, COLREGs, actuator and speed
    costs, d_stop of eq. (19), the quality 1 / (1 + J) (0 when eliminated) and J; ``out_eliminated`` (c,)
    whether the candidate collides within stage 1, fails eq. (19) or breaks the one-reversal rule.
    Element by element the arithmetic of the numpy formulation it replaced (the same operations in the
    same order), so the results are bitwise those of it.
    """
    c = end_x.shape[0]
    nt = memory.shape[0]
    d_p = coef[C_PASSING]
    d_c = coef[C_CPA_DISTANCE]
    hold = coef[C_REVERSAL_HOLD]
    for i in range(c):
        # route: offset of the end course from the line to the goal, port offsets dearer
        theta = _wrap_pi(end_course[i] - math.atan2(goal_y - end_y[i], goal_x - end_x[i]))
        off = 0.0 if goal_on_track[i] else max(abs(theta) - coef[C_ROUTE_DEADBAND], 0.0)
        q = off / (0.5 * math.pi)
        route = coef[C_ROUTE_WEIGHT] * (q * q) * (coef[C_PORT_FACTOR] if theta < 0.0 else 1.0)
        # speed loss (and excess) of the thruster speed ordered against the one for the cruise speed
        ratio = n[i] / cruise_n
        speed = coef[C_SPEED_WEIGHT] * (max(0.0, 1.0 - ratio) + max(0.0, ratio - 1.0))
        # static obstacles: saturating clearance cost of the path and of the look-ahead ray
        s = max(0.0, 1.0 - min(static_clearance[i], ray_clearance[i]) / coef[C_STATIC_CLEARANCE])
        safety = coef[C_STATIC_WEIGHT] * (s * s)
        colregs = 0.0
        if nt:
            safety = safety + free_cpa_cost[i]  # no encounter role: the CPA cost alone
        for k in range(nt):
            kind = memory[k, MEM_KIND]
            if kind == KIND_NONE:
                continue
            d = clear[i, k]
            speed0 = memory[k, MEM_SPEED0]
            dchi = _wrap_pi(end_course[i] - memory[k, MEM_COURSE0])
            dv = end_speed[i] - speed0
            if kind == KIND_STAND_ON:
                a = dchi / coef[C_STAND_ON_COURSE]
                b = dv / (coef[C_STAND_ON_SPEED_FRAC] * max(speed0, 0.5))
                colregs = colregs + coef[C_STAND_ON_WEIGHT] * (a * a + b * b)
                continue
            safety = safety + cpa_costs[i, k]
            if memory[k, MEM_EXTREMIS] != 0.0:
                continue
            port_ref = memory[k, MEM_PORT_REF]
            port = 0.0
            if not math.isnan(port_ref):
                port = _clip01((-_wrap_pi(end_course[i] - port_ref) - coef[C_PORT_TOLERANCE])
                               / coef[C_APPARENT_COURSE])
            situation = memory[k, MEM_SITUATION]
            if situation == _HO:
                # the target to starboard at the CPA (a ramp over +-d_p / 2), for passes closer than 2 d_c
                starboard_pass = _clip01(0.5 + lateral[i, k] / d_p) * _clip01(2.0 - d / d_c)
                colregs = colregs + coef[C_COLREGS_WEIGHT] * (starboard_pass + port)
            elif situation == _RCS:
                # crossing ahead of the target, the closer the worse; none beyond 2 (d_p + margin) ahead
                colregs = colregs + coef[C_COLREGS_WEIGHT] * (_clip01(1.0 - ahead[i, k] / (2.0 * d_c)) + port)
            elif situation == _LCS:  # stand-on acting under Rule 17(a)(ii): never to port, 17(c)
                colregs = colregs + coef[C_COLREGS_WEIGHT] * port
            if memory[k, MEM_APPARENT] != 0.0:
                a = dchi / coef[C_APPARENT_COURSE_END]
                na_course = max(0.0, 1.0 - a * a)
                b = (max(0.0, -dv) / max(speed0, 0.5)) / coef[C_APPARENT_SLOWING]
                na_speed = max(0.0, 1.0 - b * b)
                # Rule 14 asks for an alteration of course; elsewhere a speed reduction will do (Rule 8(b))
                na = na_course if situation == _HO else min(na_course, na_speed)
                colregs = colregs + coef[C_APPARENT_WEIGHT] * na
            side = memory[k, MEM_SIDE]
            if side != 0.0:
                lat = lateral[i, k]
                now = (1.0 if lat > 0.0 else -1.0) if abs(lat) > coef[C_SIDE_DEADBAND] else 0.0
                switched = now != 0.0 and now != side and d < d_c
                colregs = colregs + coef[C_TRANSITION_WEIGHT] * (1.0 if switched else 0.0)
        # actuators: change and reversal costs
        actuator = (coef[C_CHANGE_WEIGHT] * abs(delta[i] - delta0) / coef[C_DELTA_STEP]
                    + coef[C_N_CHANGE_WEIGHT] * abs(n[i] - n0) / coef[C_N_STEP])
        cost = route + speed + safety + colregs + actuator
        d_stop = m11 * end_speed[i] / (2.0 * d11)  # eq. (19), as in the paper mode
        eliminated = d_stop > stage1_clearance[i] or stage1_clearance[i] <= 0.0
        if not emergency:  # at most one reversal of each command per reversal_hold_s
            eliminated = eliminated or not (
                reversal_allowed(delta[i], delta0, delta_dir, delta_reversal_t, t, hold)
                and reversal_allowed(n[i], n0, n_dir, n_reversal_t, t, hold))
        out[0, i] = route
        out[1, i] = safety
        out[2, i] = colregs
        out[3, i] = actuator
        out[4, i] = speed
        out[5, i] = d_stop
        out[6, i] = 0.0 if eliminated else 1.0 / (1.0 + cost)
        out[7, i] = cost
        out_eliminated[i] = eliminated
