"""Validation as the paper reports it: steering-cycle timing [s] and heading [deg] of a re-simulation."""
from __future__ import annotations

import numpy as np
import pytest

from usv_model.identification import identify
from usv_model.maneuvers import turning_test, zigzag_test
from usv_model.params import ModelParams
from usv_model.trial import SensorNoise
from usv_model.validation import resimulate, validate


@pytest.fixture(scope="module")
def zigzag():
    return zigzag_test(10.0, 2860.0, duration_s=300.0).trial


def test_resimulation_with_the_true_model_reproduces_the_trial(zigzag):
    sim = resimulate(zigzag, ModelParams())
    assert np.allclose(sim[:, 2], zigzag.psi, atol=1e-6)
    result = validate(zigzag, ModelParams())
    assert result.heading_max_error_deg < 1e-4
    assert np.max(np.abs(result.peak_time_errors_s)) < 1e-3
    assert result.peak_time_errors_s.size >= 20


def test_a_wrong_yaw_inertia_shows_as_steering_cycle_and_heading_errors(zigzag):
    wrong = ModelParams().replace(m33=1.5 * ModelParams().m33)
    result = validate(zigzag, wrong)
    assert result.heading_max_error_deg > 0.2
    assert np.max(np.abs(result.peak_time_errors_s)) > 0.02
    summary = result.summary()
    assert summary["heading_max_error_deg"] == result.heading_max_error_deg
    assert set(summary["nrmse"]) == {"u", "v", "r", "delta", "psi"}


def test_model_identified_from_noisy_data_meets_the_papers_validation_bounds(zigzag):
    noisy = zigzag.with_noise(SensorNoise(), seed=5)
    params = identify(noisy).params
    result = validate(zigzag, params)  # against the noise-free truth of the same run
    # the paper: steering cycles within 0.5 s and heading within 2 deg except in the first period
    assert result.summary()["max_peak_time_error_after_first_period_s"] < 0.5
    assert result.heading_max_error_after_first_period_deg < 2.0


def test_turning_trial_validation_reports_table1_measures_side_by_side():
    trial = turning_test(10.0, 2860.0, duration_s=200.0).trial
    result = validate(trial, ModelParams())
    assert result.turning is not None
    for key, value in result.turning["trial"].items():
        assert result.turning["simulation"][key] == pytest.approx(value, rel=1e-6)
