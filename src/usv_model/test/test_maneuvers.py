"""Maneuver tests on the model: analytic steady turn, top speed, the paper's Table 1, zig-zag measures."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

from usv_model.dynamics import steady_surge_speed
from usv_model.maneuvers import ManeuverError, fit_circle, measure_zigzag, turning_test, zigzag_test
from usv_model.params import ModelParams

PAPER_TURN = {"turning_diameter_m": 78.03, "surge_mps": 5.48, "sway_mps": -0.28, "yaw_rate_deg_s": 7.97}


def analytic_steady_turn(delta_r: float, n_rps: float, p: ModelParams) -> tuple[float, float, float]:
    """Solve eq. (6) with u' = v' = r' = 0; the gear in steady state gives delta = K delta_r (eq. 8)."""
    delta = p.gain_k * delta_r
    thrust = p.k_thrust * n_rps**2
    tau = (thrust * math.cos(delta), thrust * math.sin(delta), thrust * math.sin(delta) * p.length_m / 2)

    def rates(x):
        u, v, r = x
        return [
            p.m22 * v * r - p.d11 * u + tau[0],
            -p.m11 * u * r - p.d22 * v + tau[1],
            (p.m11 - p.m22) * u * v - p.d33 * r + tau[2],
        ]

    u0 = steady_surge_speed(n_rps, p)
    sol, _info, ok, msg = fsolve(rates, [u0, 0.0, tau[2] / p.d33], xtol=1e-13, full_output=True)
    assert ok == 1, msg
    return float(sol[0]), float(sol[1]), float(sol[2])


@pytest.fixture(scope="module")
def turn_10_2860():
    return turning_test(10.0, 2860.0, duration_s=300.0)


def test_turning_steady_state_matches_the_analytic_solution_of_eq6(turn_10_2860):
    p = ModelParams()
    u, v, r = analytic_steady_turn(math.radians(10.0), 2860.0 / 60.0, p)
    res = turn_10_2860
    assert res.surge_mps == pytest.approx(u, rel=1e-6)
    assert res.sway_mps == pytest.approx(v, rel=1e-5)
    assert res.yaw_rate_deg_s == pytest.approx(math.degrees(r), rel=1e-6)
    # steady circle: D = 2 V / r
    assert res.turning_diameter_m == pytest.approx(2.0 * math.hypot(u, v) / r, rel=1e-5)


def test_straight_line_top_speed_is_11_mps_at_4000_rpm():
    p = ModelParams()
    assert steady_surge_speed(4000.0 / 60.0, p) == pytest.approx(11.0, rel=1e-12)
    # and the model integrates to it: 120 s (40 surge time constants) straight ahead from rest
    from usv_model.dynamics import PoddedUsvModel, initial_state

    model = PoddedUsvModel(p)
    steps = 6000
    n_top = 4000.0 / 60.0
    states = model.simulate(initial_state(n=n_top), np.zeros(steps), np.full(steps, n_top), 0.02)
    assert states[-1, 3] == pytest.approx(11.0, rel=1e-9)
    assert abs(states[-1, 4]) < 1e-12 and abs(states[-1, 5]) < 1e-12


def test_table1_turning_figures_at_the_rpm_whose_steady_surge_is_5_48():
    p = ModelParams()
    def surge_error(rpm: float) -> float:
        return analytic_steady_turn(math.radians(10.0), rpm / 60.0, p)[0] - 5.48

    rpm = brentq(surge_error, 2000.0, 4000.0, xtol=1e-9)
    res = turning_test(10.0, rpm, duration_s=300.0)
    assert res.surge_mps == pytest.approx(5.48, abs=1e-4)
    assert res.turning_diameter_m == pytest.approx(PAPER_TURN["turning_diameter_m"], rel=0.08)
    assert res.yaw_rate_deg_s == pytest.approx(PAPER_TURN["yaw_rate_deg_s"], rel=0.10)
    # sway is reported beside the paper's -0.28 m/s, not a target: it turns the bow inwards (negative)
    assert -0.28 < res.sway_mps < 0.0


def test_turning_result_measures_advance_and_tactical_diameter_beyond_the_steady_circle(turn_10_2860):
    res = turn_10_2860
    assert 0.0 < res.advance_m < res.turning_diameter_m
    assert res.tactical_diameter_m > res.turning_diameter_m * 0.95
    t0, t1 = res.steady_window_s
    assert t1 == pytest.approx(300.0) and 0.0 < t0 < t1


def test_turning_to_port_mirrors_the_starboard_turn(turn_10_2860):
    port = turning_test(-10.0, 2860.0, duration_s=300.0)
    assert port.turning_diameter_m == pytest.approx(turn_10_2860.turning_diameter_m, rel=1e-9)
    assert port.yaw_rate_deg_s == pytest.approx(-turn_10_2860.yaw_rate_deg_s, rel=1e-9)
    assert port.sway_mps == pytest.approx(-turn_10_2860.sway_mps, rel=1e-9)


def test_turning_trial_is_sampled_at_10_hz_by_default(turn_10_2860):
    t = turn_10_2860.trial.t
    assert len(t) == 3001
    assert np.allclose(np.diff(t), 0.1)


def test_too_short_turning_run_is_an_error_naming_the_fix():
    with pytest.raises(ManeuverError, match="increase duration_s"):
        turning_test(10.0, 2860.0, duration_s=40.0)


@pytest.mark.parametrize(("delta", "rpm"), [(0.0, 2860.0), (31.0, 2860.0), (10.0, 0.0), (10.0, 5000.0),
                                           (math.nan, 2860.0)])
def test_bad_maneuver_arguments_are_errors(delta, rpm):
    with pytest.raises(ManeuverError):
        turning_test(delta, rpm, duration_s=300.0)


def test_circle_fit_recovers_a_known_circle():
    a = np.linspace(0.0, 2.0 * math.pi, 50, endpoint=False)
    xc, yc, radius = fit_circle(3.0 + 40.0 * np.cos(a), -7.0 + 40.0 * np.sin(a))
    assert (xc, yc, radius) == pytest.approx((3.0, -7.0, 40.0), abs=1e-9)


def test_zigzag_starts_from_rest_and_reverses_at_the_heading_threshold():
    res = zigzag_test(10.0, 2860.0, duration_s=120.0)
    tr = res.trial
    assert tr.u[0] == 0.0 and tr.v[0] == 0.0 and tr.r[0] == 0.0
    assert tr.n[0] == pytest.approx(2860.0 / 60.0)
    assert tr.delta_cmd[0] == pytest.approx(math.radians(10.0))
    # each reversal happens at the first sample past +-10 deg of heading change
    for ts in res.switch_times_s:
        k = round(ts * 10.0)
        change = math.degrees(tr.psi[k] - tr.psi[0])
        before = math.degrees(tr.psi[k - 1] - tr.psi[0])
        assert abs(change) >= 10.0 and abs(before) < 10.0
    assert set(np.round(np.degrees(np.unique(tr.delta_cmd)), 9)) == {-10.0, 10.0}


def test_zigzag_overshoots_and_period_are_consistent_with_the_trial():
    res = zigzag_test(10.0, 2860.0, duration_s=600.0)
    assert res.first_overshoot_deg > 0.0 and res.second_overshoot_deg > 0.0
    # the 5 deg/s slew limit takes 4 s to reverse the pod, so the overshoots exceed the switch angle
    assert 10.0 < res.first_overshoot_deg < 25.0
    peak = np.max(np.degrees(res.trial.psi - res.trial.psi[0]))
    assert peak - 10.0 == pytest.approx(np.max(res.overshoots_deg[::2]), abs=1e-9)
    assert res.period_s == pytest.approx(np.mean(np.diff(res.switch_times_s[::2])), rel=0.02)
    assert np.all(res.cycle_periods_s > 4.0)
    # measuring the trial again gives the same figures
    again = measure_zigzag(res.trial, 10.0)
    assert again.period_s == res.period_s and again.first_overshoot_deg == res.first_overshoot_deg


def test_zigzag_with_the_paper_disturbance_drifts_but_still_measures():
    calm = zigzag_test(10.0, 2860.0, duration_s=200.0)
    rough = zigzag_test(10.0, 2860.0, duration_s=200.0, disturbance="paper")
    assert math.isfinite(rough.period_s) and rough.period_s != calm.period_s


def test_steady_turn_on_the_model_kernels_matches_the_independent_solution():
    from usv_model.maneuvers import steady_turn, thruster_speed_for_turning_surge

    p = ModelParams()
    expected = analytic_steady_turn(math.radians(10.0), 2860.0 / 60.0, p)
    assert steady_turn(10.0, 2860.0, p) == pytest.approx(expected, rel=1e-9)
    rpm = thruster_speed_for_turning_surge(10.0, 5.48, p)
    assert steady_turn(10.0, rpm, p)[0] == pytest.approx(5.48, rel=1e-10)
    with pytest.raises(ManeuverError, match="no thruster speed"):
        thruster_speed_for_turning_surge(10.0, 12.0, p)
