"""FcsMpcConfig: Table 2 defaults, validation, scenario overrides, the integration-step accuracy bound."""
import math

import numpy as np
import pytest

from usv_fcsmpc.config import FcsMpcConfig
from usv_fcsmpc.errors import ConfigError
from usv_fcsmpc.quality import control_set
from usv_model.dynamics import PoddedUsvModel, initial_state, thruster_speed_for_surge


def test_defaults_are_table_2():
    cfg = FcsMpcConfig()
    assert math.degrees(cfg.delta_rate_radps) == pytest.approx(5.0)
    assert math.degrees(cfg.delta_step_rad) == pytest.approx(1.0)
    assert math.degrees(cfg.delta_max_rad) == pytest.approx(30.0)
    assert (cfg.n_rate_rps2, cfg.n_step_rps) == (6.7, 1.7)
    assert cfg.n_max_rps * 60.0 == pytest.approx(4000.0)
    assert (cfg.prediction_time_s, cfg.control_interval_s) == (15.0, 1.0)
    assert (cfg.distance_range_m, cfg.d_max_m) == (200.0, 200.0)
    assert cfg.weights == (1.0, 2.0, 1.0, 0.5, 0.25)
    assert cfg.own_radius_m == pytest.approx(7.02 / 2.0)
    assert (cfg.dcpa_max_m, cfg.tcpa_min_s) == (300.0, 30.0)
    assert cfg.prediction_steps * cfg.integration_step_s == pytest.approx(15.0)


def test_from_mapping_accepts_field_names_and_mariner_units():
    cfg = FcsMpcConfig.from_mapping({"delta_step_deg": 0.5, "n_step_rpm": 50, "prediction_time_s": 10,
                                     "weights": [1, 1, 1, 1, 1]}, "s.yaml")
    assert cfg.delta_step_rad == pytest.approx(math.radians(0.5))
    assert cfg.n_step_rps == pytest.approx(50.0 / 60.0)
    assert cfg.prediction_time_s == 10.0
    assert cfg.weights == (1.0, 1.0, 1.0, 1.0, 1.0)
    assert FcsMpcConfig.from_mapping(None) == FcsMpcConfig()


@pytest.mark.parametrize(("data", "match"), [
    ({"delta_stpe_deg": 1.0}, r"s\.yaml: unknown CAS parameter 'delta_stpe_deg'"),
    ({"delta_step_deg": 1.0, "delta_step_rad": 0.1}, "given twice"),
    ({"distance_range_m": math.nan}, "'distance_range_m' must be finite"),
    ({"distance_range_m": -1.0}, "'distance_range_m' must be > 0"),
    ({"weights": [1, 2, 3]}, "weights"),
    ({"weights": "1,2,3,4,5"}, "weights"),
    ({"prediction_time_s": 15.1}, "whole multiple"),
    ({"safety_sample_s": 0.3}, "whole multiple"),
    ({"safety_sample_s": 2.0}, "multiple of safety_sample_s"),
    ({"n_max_rpm": True}, "must be a number"),
    ([1, 2], "must be a mapping"),
])
def test_bad_overrides_are_errors_naming_key_and_source(data, match):
    with pytest.raises(ConfigError, match=match):
        FcsMpcConfig.from_mapping(data, "s.yaml")


def test_lookahead_may_be_switched_off_but_not_negative():
    assert FcsMpcConfig(safety_lookahead_m=0.0).safety_lookahead_m == 0.0
    with pytest.raises(ConfigError, match=">= 0"):
        FcsMpcConfig(safety_lookahead_m=-1.0)


def test_integration_step_keeps_end_point_within_half_a_metre_of_rk4_at_10_ms():
    """The issue's bound for a step above 0.1 s; measured worst case ~0.04 m at 0.25 s."""
    cfg = FcsMpcConfig()
    model = PoddedUsvModel()
    worst = 0.0
    for u0, d0 in [(0.0, 0.0), (5.0, math.radians(25.0)), (11.0, math.radians(-30.0)), (11.0, 0.0)]:
        s0 = initial_state(psi=0.3, u=u0, n=thruster_speed_for_surge(u0), delta=d0)
        delta, n = control_set(s0[8], s0[9], cfg)
        for i in range(0, delta.shape[0], 4):
            coarse = model.simulate(s0, np.full(cfg.prediction_steps, delta[i]),
                                    np.full(cfg.prediction_steps, n[i]), cfg.integration_step_s)
            fine = model.simulate(s0, np.full(1500, delta[i]), np.full(1500, n[i]), 0.01)
            worst = max(worst, math.hypot(*(coarse[-1, :2] - fine[-1, :2])))
    assert worst < 0.1  # well inside the 0.5 m the issue allows
