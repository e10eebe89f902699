"""Identification round trips (the issue's figures), the Euler bias it avoids, and bad-input behaviour."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from usv_model.errors import IdentificationError
from usv_model.identification import (
    IDENTIFIED,
    IllConditionedWarning,
    ResampledTrialWarning,
    identify,
    recursive_least_squares,
    relative_errors,
)
from usv_model.maneuvers import turning_test, zigzag_test
from usv_model.params import ModelParams
from usv_model.trial import SensorNoise, Trial

TRUTH = ModelParams()


@pytest.fixture(scope="module")
def zigzag() -> Trial:
    """The issue's identification trial: 10/10 zig-zag from rest at 2860 r/min, 600 s at 10 Hz."""
    return zigzag_test(10.0, 2860.0, duration_s=600.0).trial


@pytest.fixture(scope="module")
def noisy(zigzag) -> Trial:
    """The same trial with the issue's sensor noise (seeded)."""
    return zigzag.with_noise(SensorNoise(), seed=7)


@pytest.fixture(scope="module")
def clean_fit(zigzag):
    return identify(zigzag)


@pytest.fixture(scope="module")
def clean_rls(zigzag):
    return identify(zigzag, refine=False)


@pytest.fixture(scope="module")
def noisy_fit(noisy):
    return identify(noisy)


def _slice(trial: Trial, start: int, stop: int | None = None) -> Trial:
    names = ("t", "x", "y", "psi", "u", "v", "r", "delta", "delta_cmd", "n")
    return replace(trial, **{n: getattr(trial, n)[start:stop] for n in names})


def _assert_within(params: ModelParams, percent: float) -> None:
    errors = relative_errors(params, TRUTH)
    worst = max(errors, key=lambda k: abs(errors[k]))
    assert abs(errors[worst]) < percent, f"{worst} off by {errors[worst]:.3f} % (all: {errors})"


def test_noise_free_round_trip_recovers_all_nine_parameters_within_half_a_percent(clean_fit):
    result = clean_fit
    assert result.refined
    _assert_within(result.params, 0.5)
    assert all(v < 1e-3 for v in result.nrmse.values())


def test_noise_free_rls_alone_is_unbiased_at_10_hz(clean_rls):
    result = clean_rls
    _assert_within(result.params, 0.5)
    assert result.params == result.rls_params


def test_euler_discretisation_of_eq10_is_biased_where_ours_is_not(zigzag):
    # eq. (10)'s Euler form, the paper's three free regressions, on the same noise-free data
    tr = zigzag
    h = tr.sample_period_s
    tau_v = TRUTH.k_thrust * tr.n**2 * np.sin(tr.delta)
    phi = np.column_stack([-tr.v, tr.u * tr.r, tau_v])[:-1]
    (a_v, _c_v, b_v), *_ = np.linalg.lstsq(phi, np.diff(tr.v) / h, rcond=None)
    euler_m22, euler_d22 = 1.0 / b_v, a_v / b_v
    assert abs(euler_m22 / TRUTH.m22 - 1.0) > 0.03 and abs(euler_d22 / TRUTH.d22 - 1.0) > 0.03
    # the free-decay limit the issue quotes: (1 - exp(-a h)) / h reads d22/m22 16 % low at 10 Hz
    a = TRUTH.d22 / TRUTH.m22
    assert (1.0 - math.exp(-a * h)) / h / a - 1.0 == pytest.approx(-0.16, abs=0.005)
    ours = identify(tr, refine=False, coupling="free").params  # same data, modulating functions
    assert abs(ours.m22 / TRUTH.m22 - 1.0) < 1e-3 and abs(ours.d22 / TRUTH.d22 - 1.0) < 1e-3


def test_noisy_round_trip_is_within_5_percent(noisy_fit):
    result = noisy_fit
    _assert_within(result.params, 5.0)
    # the fit explains the data down to the noise: v is the noisiest output relative to its spread
    assert result.nrmse["r"] < 0.05 and result.nrmse["delta"] < 0.05 and result.nrmse["v"] < 0.3
    noise = SensorNoise()
    rms = result.residual_rms
    assert rms["u"] == pytest.approx(noise.surge_mps, rel=0.05)
    assert rms["v"] == pytest.approx(noise.sway_mps, rel=0.05)
    assert rms["r"] == pytest.approx(noise.yaw_rate_radps, rel=0.05)
    assert rms["delta"] == pytest.approx(noise.delta_rad, rel=0.05)
    # the reported one-sigma uncertainties are consistent with the actual errors
    errors = relative_errors(result.params, TRUTH)
    for name in IDENTIFIED:
        assert 0.0 < result.std_percent[name] < 2.0
        assert abs(errors[name]) < 4.0 * result.std_percent[name] + 0.01, name


def test_noisy_round_trip_with_a_noisy_compass_too_is_within_5_percent(zigzag):
    noise = SensorNoise(heading_rad=math.radians(0.2))
    result = identify(zigzag.with_noise(noise, seed=11))
    _assert_within(result.params, 5.0)


def _worst(params: ModelParams) -> float:
    return max(abs(v) for v in relative_errors(params, TRUTH).values())


def test_equation_error_rls_is_biased_by_noise_compensation_and_refinement_remove_it(noisy, noisy_fit):
    plain = identify(noisy, refine=False, bias_compensation=False).params
    assert _worst(plain) > 15.0                      # errors in variables
    assert _worst(noisy_fit.rls_params) < 15.0       # bias-compensated RLS
    assert _worst(noisy_fit.params) < 1.5            # output-error refinement


def test_three_times_the_issue_noise_still_identifies_within_5_percent(zigzag):
    noise = SensorNoise(position_m=1.5, surge_mps=0.06, sway_mps=0.06, yaw_rate_radps=math.radians(0.6),
                        delta_rad=math.radians(0.6))
    result = identify(zigzag.with_noise(noise, seed=2))
    _assert_within(result.params, 5.0)


def test_noise_estimate_from_second_differences_recovers_sigma(zigzag):
    from usv_model.identification import noise_sigma

    noisy = zigzag.with_noise(SensorNoise(), seed=3)
    assert noise_sigma(noisy.u) == pytest.approx(0.02, rel=0.05)
    assert noise_sigma(noisy.r) == pytest.approx(math.radians(0.2), rel=0.05)
    assert noise_sigma(zigzag.v) < 1e-3  # a smooth signal reads as (almost) noise-free


def test_forgetting_factor_tracks_and_still_recovers_noise_free_parameters(zigzag):
    result = identify(zigzag, refine=False, forgetting=0.999)
    _assert_within(result.params, 0.5)


@pytest.mark.parametrize("forgetting", [0.0, 1.5, -0.1])
def test_bad_forgetting_factor_is_an_error(zigzag, forgetting):
    with pytest.raises(IdentificationError, match="forgetting factor"):
        identify(zigzag, refine=False, forgetting=forgetting)


def test_free_coupling_reproduces_the_paper_three_independent_regressions_on_clean_data(zigzag):
    result = identify(zigzag, refine=False, coupling="free")
    _assert_within(result.params, 0.5)
    check = result.coriolis_check
    assert check["-m11/m22"] == pytest.approx(check["-m11/m22 implied"], rel=1e-3)


def test_a_turning_test_does_not_excite_the_steering_gear():
    trial = turning_test(10.0, 2860.0, duration_s=300.0).trial
    with pytest.raises(IdentificationError, match="delta_cmd_rad"):
        identify(trial)


def test_a_zigzag_at_steady_speed_cannot_separate_m11_from_d11(zigzag):
    with pytest.raises(IdentificationError, match=r"u_mps.*start the zig-zag from rest"):
        identify(_slice(zigzag, 300))


def test_weakly_exciting_surge_warns_with_its_condition_number(zigzag):
    expected = r"surge regression is ill-conditioned \(condition number \d+"
    with pytest.warns(IllConditionedWarning, match=expected):
        result = identify(_slice(zigzag, 50), refine=False)
    assert result.condition_numbers["surge"] > 300.0


def test_too_short_trial_is_an_error(zigzag):
    with pytest.raises(IdentificationError, match=r"too short: 2\.9 s, identification needs at least 12 s"):
        identify(_slice(zigzag, 0, 30))


def test_rls_matches_batch_least_squares_on_a_known_linear_problem():
    rng = np.random.default_rng(3)
    phi = rng.normal(size=(500, 3)) * [1.0, 100.0, 0.01]
    theta_true = np.array([2.0, -0.5, 300.0])
    y = phi @ theta_true
    theta, history, cond = recursive_least_squares(phi, y)
    assert theta == pytest.approx(theta_true, rel=1e-7)  # P0 = 1e6 is a 1e-6 ridge
    assert history.shape == (500, 3)
    assert cond < 2.0  # columns normalised before the recursion


def test_identified_params_keep_the_given_length_and_thrust_coefficient(clean_fit):
    result = clean_fit
    assert result.params.length_m == TRUTH.length_m and result.params.k_thrust == TRUTH.k_thrust
    assert set(result.summary()) >= {*[n for n in IDENTIFIED if n != "gain_k"], "K", "nrmse"}


def test_irregular_sampling_is_resampled_with_a_warning_and_keeps_the_hull_parameters():
    fine = zigzag_test(10.0, 2860.0, duration_s=300.0, sample_hz=100.0).trial
    rng = np.random.default_rng(0)
    idx = np.cumsum(rng.integers(8, 13, size=3500))
    names = ("t", "x", "y", "psi", "u", "v", "r", "delta", "delta_cmd", "n")
    irregular = replace(fine, **{n: getattr(fine, n)[idx[idx < len(fine)]] for n in names})
    with pytest.warns(ResampledTrialWarning, match="resampled to a uniform 0.1 s grid"):
        result = identify(irregular)
    assert "resampled" in result.trial.source
    errors = relative_errors(result.params, TRUTH)
    assert all(abs(errors[n]) < 1.0 for n in ("m11", "d11", "m22", "d22", "m33", "d33")), errors
