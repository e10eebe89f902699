"""
The FCS-MPC control set, eq. (14)-(16), and quality function, eq. (17)-(24) (Sun et al. 2018, Sect. V).

Frame: NED (x north, y east, psi clockwise from north), SI units, radians. Vectorised over the c
candidates; no loops over candidates, no model integration here (see :mod:`usv_fcsmpc.controller`).
The choices the paper leaves open are listed in the :mod:`usv_fcsmpc.controller` module docstring.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import FcsMpcConfig

#: Offsets closer than this fraction of a discrete step are the same offset.
_STEP_TOL = 1e-9
#: Qualities within this relative distance of the best are ties (broken by the smallest change).
TIE_RTOL = 1e-12


def _offsets(reach: float, step: float) -> list[float]:
    """Every multiple of ``step`` within +-``reach``, plus +-``reach`` itself when it is not one."""
    k = math.floor(reach / step + _STEP_TOL)
    offs = [i * step for i in range(-k, k + 1)]
    if reach - k * step > _STEP_TOL * step:
        offs = [-reach, *offs, reach]
    return offs


def control_set(delta0: float, n0: float, config: FcsMpcConfig) -> tuple[np.ndarray, np.ndarray]:
    """
    The finite control set S of eq. (14)-(16) around the current (delta0 [rad], n0 [r/s]).

    Every delta0 + k delta_d within +-delta_dot Dt and every n0 + k n_d within +-n_dot Dt, with the
    reachable extremes +-delta_dot Dt and +-n_dot Dt added when they are not multiples of the step;
    the grid is clipped to S_m of eq. (15) and duplicates created by the clipping are removed (S is a
    set). The current values (offset 0) are always included. With the Table 2 values the grid is
    11 x 9 = 99 (eq. 16 writes (2 delta_dot Dt / delta_d)(2 n_dot Dt / n_d) = 78.8, counting intervals
    rather than points).

    Returns
    -------
    delta, n : ndarray, shape (c,)
        Candidate commands [rad], [r/s], ordered by delta, then n (ascending).
    """
    dt = config.control_interval_s
    dm = config.delta_max_rad
    nmax = config.n_max_rps
    d0 = min(max(float(delta0), -dm), dm)
    n0c = min(max(float(n0), 0.0), nmax)
    d_off = _offsets(config.delta_rate_radps * dt, config.delta_step_rad)
    n_off = _offsets(config.n_rate_rps2 * dt, config.n_step_rps)
    d = sorted({min(max(d0 + o, -dm), dm) for o in d_off})  # a set: clipping merges duplicates
    n = sorted({min(max(n0c + o, 0.0), nmax) for o in n_off})
    return np.repeat(np.array(d), len(n)), np.tile(np.array(n), len(d))


@dataclass(frozen=True)
class Scores:
    """
    Raw sub-scores, elimination and quality of every candidate (shapes (c,)).

    Attributes
    ----------
    attainability : f1 = pi - theta, eq. (17) [rad]
    safety : f2 = do_i, eq. (18) [m]
    compliance : f3, eq. (20) [rad]
    stability : f4 = delta_m - |delta_i|, eq. (21) [rad]
    rapidity : f5 = V_p, eq. (22) [m/s]
    stop_distance : d_stop of eq. (19) [m]
    eliminated : bool, removed by eq. (19) (d_stop > do_i over the prediction) or colliding (do_i <= 0)
    quality : f_Q of eq. (24) over the surviving candidates, 0 for eliminated ones
    """

    attainability: np.ndarray
    safety: np.ndarray
    compliance: np.ndarray
    stability: np.ndarray
    rapidity: np.ndarray
    stop_distance: np.ndarray
    eliminated: np.ndarray
    quality: np.ndarray


def wrap_pi(a: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def score_candidates(end_x: np.ndarray, end_y: np.ndarray, end_psi: np.ndarray, end_speed: np.ndarray,
                     min_clearance: np.ndarray, lookahead_clearance: np.ndarray | None, delta: np.ndarray,
                     delta0: float, compliance_active: bool, goal: tuple[float, float], config: FcsMpcConfig,
                     m11: float, d11: float) -> Scores:
    """
    Evaluate eq. (17)-(24) for c candidates from their predicted end states and path clearances.

    Parameters
    ----------
    end_x, end_y, end_psi, end_speed : ndarray, shape (c,)
        Predicted position [m], heading [rad] and speed sqrt(u^2 + v^2) [m/s] at the end of the prediction.
    min_clearance : ndarray, shape (c,)
        Minimum clearance over the prediction to every obstacle and target (eq. 25 radii), capped at d_r;
        decides eq. (19) and collisions.
    lookahead_clearance : ndarray, shape (c,), or None
        Clearance of the look-ahead ray to the static obstacles (see the controller docstring); do_i is
        min(min_clearance, max(lookahead_clearance, 0)). None: do_i from min_clearance alone.
    delta : ndarray, shape (c,)
        Candidate propulsion angle commands [rad].
    delta0 : float
        The current propulsion angle command [rad] (eq. 20's delta).
    compliance_active : bool
        Whether eq. (20) applies: some target satisfies eq. (13) in an HO or RCS situation.
    goal : (float, float)
        Goal position (north, east) [m].
    config : FcsMpcConfig
    m11, d11 : float
        Surge inertia [kg] and damping [kg/s] of the model, for the deceleration of eq. (19).
    """
    nav = np.arctan2(goal[1] - end_y, goal[0] - end_x)
    theta = np.abs(wrap_pi(nav - end_psi))
    f1 = np.pi - theta
    do = min_clearance if lookahead_clearance is None else np.minimum(min_clearance,
                                                                      np.maximum(lookahead_clearance, 0.0))
    f2 = np.where(do < config.distance_range_m, do, config.d_max_m)
    if compliance_active:
        f3 = np.maximum(delta - delta0, 0.0)
    else:
        f3 = np.zeros_like(delta)
    f4 = config.delta_max_rad - np.abs(delta)
    f5 = np.asarray(end_speed, dtype=np.float64)
    # eq. (19) with V-dot the model's deceleration at n = 0 from V: d11 V / m11, so d_stop = m11 V / (2 d11)
    d_stop = m11 * f5 / (2.0 * d11)
    eliminated = (d_stop > min_clearance) | (min_clearance <= 0.0)
    quality = np.zeros_like(f1)
    keep = ~eliminated
    if np.any(keep):
        total = np.zeros_like(f1)
        for weight, f in zip(config.weights, (f1, f2, f3, f4, f5), strict=True):
            fk = f[keep]
            s = float(np.sum(fk))
            if s > 0.0 and weight != 0.0:
                total[keep] += weight * fk / s
        quality = np.where(keep, total, 0.0)
    return Scores(f1, f2, f3, f4, f5, d_stop, eliminated, quality)


def select_candidate(scores: Scores, delta: np.ndarray, n: np.ndarray, delta0: float, n0: float) -> int:
    """
    Index of the surviving candidate of maximal quality (eq. 24), or -1 if none survives.

    Ties (within ``TIE_RTOL``) go to the smallest change |delta_i - delta0|, then |n_i - n0|, then the
    lower index, so that the choice is deterministic and does not move the actuators without reason.
    """
    keep = ~scores.eliminated
    if not np.any(keep):
        return -1
    q = np.where(keep, scores.quality, -np.inf)
    best = float(np.max(q))
    ties = np.flatnonzero(q >= best - TIE_RTOL * max(abs(best), 1.0))
    if ties.size == 1:
        return int(ties[0])
    order = np.lexsort((ties, np.abs(n[ties] - n0), np.abs(delta[ties] - delta0)))
    return int(ties[order[0]])
