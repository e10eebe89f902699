"""Known answers of the model kernels: RK4 order, the eq. (27) disturbance, slew limits, steady gear."""
from __future__ import annotations

import math

import numpy as np
import pytest

from usv_model.dynamics import (
    DELTA,
    DELTA_R,
    N,
    PoddedUsvModel,
    initial_state,
    paper_disturbance_forces,
)
from usv_model.params import ModelParams


def _turn_in(h: float, duration: float = 20.0) -> np.ndarray:
    """Smooth test problem: gear already at its steady angle, so no slew ramp kinks inside a step."""
    p = ModelParams()
    delta_r = math.radians(8.0)
    s0 = initial_state(u=5.0, delta=p.gain_k * delta_r, n=45.0, params=p)
    steps = round(duration / h)
    out = PoddedUsvModel(p).simulate(s0, np.full(steps, delta_r), np.full(steps, 45.0), h)
    return out[-1]


def test_rk4_converges_with_fourth_order():
    ref = _turn_in(0.0025)
    errors = [np.max(np.abs(_turn_in(h)[:6] - ref[:6])) for h in (0.1, 0.05, 0.025)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert orders == pytest.approx([4.0, 4.0], abs=0.5)


@pytest.mark.parametrize("t", [0.0, 3.7, 10.0, 125.0])
def test_paper_disturbance_forces_follow_eq27(t):
    b_u, b_v, b_r = paper_disturbance_forces(t)
    assert b_u == pytest.approx(800.0 * (1 + 0.5 * math.sin(0.2 * t) + 0.3 * math.cos(0.5 * t)), rel=1e-14)
    assert b_v == pytest.approx(800.0 * (1 + 0.5 * math.sin(0.2 * t) + 0.3 * math.cos(0.4 * t)), rel=1e-14)
    assert b_r == pytest.approx(800.0 * (1 + 0.2 * math.sin(0.1 * t) + 0.2 * math.cos(0.2 * t)), rel=1e-14)


def test_paper_disturbance_at_t0_is_1040_1040_960():
    assert paper_disturbance_forces(0.0) == pytest.approx((1040.0, 1040.0, 960.0), rel=1e-14)


def test_command_slew_limits_are_5_deg_per_s_and_6_7_rps2():
    model = PoddedUsvModel()
    s = initial_state()
    s = model.step(s, math.radians(20.0), 30.0, 0.0, 1.0)
    assert s[DELTA_R] == pytest.approx(math.radians(5.0), rel=1e-12)
    assert s[N] == pytest.approx(6.7, rel=1e-12)


def test_steering_gear_settles_at_k_times_the_command():
    model = PoddedUsvModel()
    s = initial_state()
    steps = 1500
    out = model.simulate(s, np.full(steps, math.radians(10.0)), np.zeros(steps), 0.02)
    assert out[-1, DELTA] == pytest.approx(1.02 * math.radians(10.0), rel=1e-6)
