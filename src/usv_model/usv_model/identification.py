"""
Identification of the podded USV model from a trial (Sun et al. 2018, Sect. III-C, eq. 9-10).

Two stages:

1. Equation-error recursive least squares. Each line of eq. (6) is a MISO subsystem, linear in its
   coefficients; the three are estimated by MIMO-RLS (one RLS per output with a common forgetting
   factor), the steering gear eq. (8) by ordinary RLS from delta_r to delta::

       u' = -(d11/m11) u + (m22/m11) v r + (1/m11) tau_u
       v' = -(d22/m22) v - (m11/m22) u r + (1/m22) tau_v
       r' = -(d33/m33) r + ((m11 - m22)/m33) u v + (1/m33) tau_r
       delta'' = -2 zeta omega_n delta' - omega_n^2 delta + K omega_n^2 delta_r

   with tau from eq. (7), T = k_T n^2 (L and k_T given). Masses follow from the input gains
   (m11 = 1/b_u, ...), dampings from the pole coefficients (d11 = a_u m11, ...); a Coriolis
   coefficient estimated freely (surge; all three with ``coupling="free"``) is reported beside the
   value the identified masses imply, as a consistency check.

   Discretisation. The paper's Euler form, eq. (10), replaces y' by (y(k+1) - y(k))/h; at 10 Hz with
   m22/d22 = 0.28 s and m33/d33 = 0.18 s this misreads d/m of a free decay by about 16 %
   ((1 - exp(-a h))/h instead of a), and on the 10/10 zig-zag from rest it still biases the sway and
   yaw coefficients by 1.5-6 % (noise-free). We use instead the
   *modulating-function* (integral) form, which is exact in continuous time: each equation is
   multiplied by a smooth window w(t) = sin^4(pi t / T_w) on [0, T_w] and integrated, and because w
   and w' vanish at both ends, integration by parts moves every derivative onto the known window::

       integral(w y') = -integral(w' y),   integral(w delta'') = integral(w'' delta)

   so no derivative of the (noisy) data is formed and every integral is of smooth data times a window
   whose derivatives vanish at the ends, which the trapezoid rule on the samples evaluates with an
   error far below that of any difference quotient (Euler-Maclaurin). One regression row per window
   start; windows overlap. It is a linear filter applied to both sides of the ODE (a state-variable
   filter in disguise), so it keeps the paper's linear-in-parameters regression and its RLS.

   Noise. Noise on the regressors attenuates equation-error estimates (errors in variables). The
   noise of each measured signal is estimated from its second differences and the bias is removed
   (bias-compensated least squares, applied to the final RLS estimate); the RLS running estimates of
   Fig. 7 stay uncompensated.

   Coupling. The paper estimates each MISO subsystem with its Coriolis coefficient free
   (``coupling="free"``). In sway, u r and tau_v are nearly collinear (they differ by the small d22 v),
   so with noisy data that regression breaks down; by default (``coupling="structured"``) surge is
   estimated freely and the Coriolis terms of sway and yaw are then written with the masses already
   found. Noise-free, both are unbiased (< 0.3 %); with the issue's noise the bias-compensated
   structured estimate is within about 10 %, which stage 2 then removes.

2. Output-error refinement (default). Even bias-compensated, equation error uses the noisy
   signals as regressors and is far from efficient (errors of several percent at the issue's noise,
   from the near-collinearity above); the standard cure is to simulate the model over the trial with
   the same RK4 kernels as everything else (:func:`usv_model.dynamics.simulate_series`), driven by
   the recorded command delta_cmd and thruster speed n, and to fit the simulated u, v, r, delta and
   heading psi to the measured ones with ``scipy.optimize.least_squares`` (log-parameters, starting
   from the RLS estimate). The initial u, v, r, delta and a heading offset are estimated with the
   parameters, and a second pass weights each output by its residual RMS (maximum likelihood for
   white noise).

Fit quality is the NRMSE of each output: RMS(simulated - measured) / std(measured).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ._jit import njit
from .dynamics import DELTA, DELTA_DOT, DELTA_R, PSI, STATE_SIZE, N, R, U, V, ramp, simulate_series
from .errors import IdentificationError
from .params import PARAM_ORDER, ModelParams
from .trial import MIN_SAMPLES, Trial

#: Names of the identified parameters, in the order of the ``--json`` output.
IDENTIFIED = ("m11", "d11", "m22", "d22", "m33", "d33", "omega_n", "zeta", "gain_k")
#: Condition number (of the column-normalised regressor) above which a regression warns. The 10/10
#: zig-zag from rest gives 20-180; a zig-zag entered at speed gives about 500 in surge.
COND_WARN = 300.0
#: Condition number above which a regression is treated as singular (unexciting data).
COND_FAIL = 1.0e8
#: Default modulating-window length [s]: longer than the sway/yaw time constants, short against a
#: zig-zag half-cycle, so the rows still see the transients that separate damping from inertia.
DEFAULT_WINDOW_S = 4.0
#: Coarsest sample period identification accepts [s]: the sway and yaw time constants of a USV of this
#: size are 0.2-0.3 s and the steering gear's fast one about 0.13 s.
MAX_SAMPLE_PERIOD_S = 0.25
#: Fewest modulating windows a trial must span.
MIN_WINDOWS = 3
#: Relative sample-period jitter above which a trial is resampled to a uniform grid.
MAX_JITTER = 0.01
#: Largest RK4 step of the output-error simulation [s] (RK4 at 0.05 s is exact to < 1e-4 % here).
OE_MAX_STEP_S = 0.05
#: Floor of the output-error residual scales, relative to each output's spread (noise-free data).
OE_SCALE_FLOOR = 1.0e-4
#: Output-error passes: the first weights outputs by their spread, later ones by the residual RMS.
OE_PASSES = 2
#: Initial covariance of RLS on normalised regressors (a negligible 1e-6 ridge).
RLS_P0 = 1.0e6


class IllConditionedWarning(UserWarning):
    """A regression of the identification is ill-conditioned; its estimate is unreliable."""


class ResampledTrialWarning(UserWarning):
    """An irregularly sampled trial was resampled; command timing is quantised to the new grid."""


@dataclass(frozen=True)
class RegressionResult:
    """
    One MISO (or SISO) regression solved by RLS.

    Attributes
    ----------
    name : str
        ``"surge"``, ``"sway"``, ``"yaw"`` or ``"steering_gear"``.
    regressors : tuple of str
        Names of the coefficients in ``theta``.
    theta : ndarray, shape (p,)
        Final estimate (RLS, bias-compensated for measurement noise unless disabled).
    history : ndarray, shape (rows, p)
        The estimate after each row (the identification curves of Fig. 7).
    history_t : ndarray, shape (rows,)
        End time of each row's window [s].
    condition_number : float
        2-norm condition number of the column-normalised regressor matrix.
    residual_rms : float
        RMS of the final equation error (in the units of the filtered equation).
    theta_rls : ndarray, shape (p,)
        The plain RLS estimate before bias compensation (equal to ``theta`` without it).
    """

    name: str
    regressors: tuple[str, ...]
    theta: np.ndarray
    history: np.ndarray = field(repr=False)
    history_t: np.ndarray = field(repr=False)
    condition_number: float
    residual_rms: float
    theta_rls: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class IdentificationResult:
    """
    Identified model and fit quality.

    Attributes
    ----------
    params : ModelParams
        Final parameters (refined if ``refined``); L, k_T and the limits come from the prior params.
    rls_params : ModelParams
        The RLS (equation-error) estimate.
    refined : bool
        Whether the output-error refinement ran.
    regressions : dict of str to RegressionResult
        ``surge``, ``sway``, ``yaw``, ``steering_gear``.
    nrmse : dict of str to float
        NRMSE of ``u``, ``v``, ``r``, ``delta`` of the re-simulation with ``params``.
    condition_numbers : dict of str to float
        Per regression.
    coriolis_check : dict of str to float
        The free Coriolis coefficients against their values implied by the identified masses.
    std_percent : dict of str to float
        One-sigma uncertainty of each identified parameter [%] from the output-error Jacobian (Gauss-
        Newton covariance with the residuals scaled to their RMS); empty without refinement.
    residual_rms : dict of str to float
        RMS of the final output-error residuals of u [m/s], v [m/s], r [rad/s], delta [rad], psi [rad]:
        the measurement noise when the model fits.
    simulated : ndarray, shape (samples, 10)
        Re-simulated full states at the trial's sample times.
    trial : Trial
        The trial used (resampled if its sampling was irregular).
    """

    params: ModelParams
    rls_params: ModelParams
    refined: bool
    regressions: dict[str, RegressionResult]
    nrmse: dict[str, float]
    condition_numbers: dict[str, float]
    coriolis_check: dict[str, float]
    std_percent: dict[str, float]
    residual_rms: dict[str, float]
    simulated: np.ndarray = field(repr=False)
    trial: Trial = field(repr=False)
    optimizer_message: str = ""

    def summary(self) -> dict[str, float | dict[str, float]]:
        """The ``--json`` object: the nine parameters, ``nrmse`` and ``condition_numbers``."""
        p = self.params
        out: dict[str, float | dict[str, float]] = {
            "m11": p.m11, "d11": p.d11, "m22": p.m22, "d22": p.d22, "m33": p.m33, "d33": p.d33,
            "omega_n": p.omega_n, "zeta": p.zeta, "K": p.gain_k,
        }
        out["nrmse"] = dict(self.nrmse)
        out["condition_numbers"] = dict(self.condition_numbers)
        out["refined"] = self.refined
        return out


@njit
def _rls_kernel(phi: np.ndarray, y: np.ndarray, forgetting: float, p0: float, history: np.ndarray) -> None:
    """
    Recursive least squares (eq. 9 family) over the rows of ``phi`` (rows, p); writes estimates.

    theta_k = theta_{k-1} + K_k (y_k - phi_k theta_{k-1}),  K_k = P phi_k / (lambda + phi_k P phi_k),
    P_k = (P - K_k phi_k P) / lambda.
    """
    rows, p = phi.shape
    theta = np.zeros(p)
    pm = np.eye(p) * p0
    pphi = np.empty(p)
    for k in range(rows):
        denom = forgetting
        for i in range(p):
            acc = 0.0
            for j in range(p):
                acc += pm[i, j] * phi[k, j]
            pphi[i] = acc
            denom += phi[k, i] * acc
        err = y[k]
        for i in range(p):
            err -= phi[k, i] * theta[i]
        for i in range(p):
            theta[i] += pphi[i] / denom * err
        for i in range(p):
            for j in range(p):
                pm[i, j] = (pm[i, j] - pphi[i] * pphi[j] / denom) / forgetting
        history[k, :] = theta


def recursive_least_squares(phi: np.ndarray, y: np.ndarray, forgetting: float = 1.0
                            ) -> tuple[np.ndarray, np.ndarray, float]:
    """
    Solve ``y ~ phi theta`` by RLS with forgetting factor ``forgetting`` in (0, 1].

    Columns are normalised to unit RMS internally (conditioning), and the estimates scaled back.

    Returns
    -------
    theta : ndarray, shape (p,)
    history : ndarray, shape (rows, p)
        The estimate after each row.
    condition_number : float
        Of the column-normalised ``phi``.
    """
    phi = np.asarray(phi, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if not 0.0 < forgetting <= 1.0:
        raise IdentificationError(f"forgetting factor must be in (0, 1], got {forgetting!r}")
    scale = np.sqrt(np.mean(phi * phi, axis=0))
    if np.any(scale == 0.0) or not np.all(np.isfinite(scale)):
        raise IdentificationError("a regressor is identically zero: the data do not excite it")
    phin = phi / scale
    cond = float(np.linalg.cond(phin))
    history = np.empty_like(phin)
    _rls_kernel(np.ascontiguousarray(phin), np.ascontiguousarray(y), float(forgetting), RLS_P0, history)
    history /= scale
    return history[-1].copy(), history, cond


def _window(samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """w, w', w'' of w(s) = sin^4(pi s) on s in [0, 1] at ``samples`` points (per unit window length)."""
    s = np.linspace(0.0, 1.0, samples)
    a = math.pi * s
    sn, cs = np.sin(a), np.cos(a)
    w = sn**4
    dw = 4.0 * math.pi * sn**3 * cs
    ddw = math.pi**2 * (12.0 * sn**2 * cs**2 - 4.0 * sn**4)
    return w, dw, ddw


def _slew_limited_command(trial: Trial, params: ModelParams) -> np.ndarray:
    """delta_r at the samples: the recorded command through the pod's slew limit (ZOH command)."""
    out = np.empty(len(trial))
    out[0] = float(np.clip(trial.delta[0], -params.delta_max_rad, params.delta_max_rad))
    dmax = params.delta_max_rad
    for k in range(len(trial) - 1):
        cmd = min(max(trial.delta_cmd[k], -dmax), dmax)
        out[k + 1] = ramp(out[k], cmd, params.delta_cmd_rate_radps, trial.t[k + 1] - trial.t[k])
    return out


def _uniform(trial: Trial) -> Trial:
    """Return the trial on a uniform grid (linear interpolation; ZOH for the command) if it is irregular."""
    dt = np.diff(trial.t)
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) <= MAX_JITTER * h:
        return trial
    t = trial.t[0] + h * np.arange(math.floor(trial.duration_s / h + 1e-9) + 1)
    cols = {name: np.interp(t, trial.t, getattr(trial, name))
            for name in ("x", "y", "psi", "u", "v", "r", "delta", "n")}
    idx = np.searchsorted(trial.t, t, side="right") - 1
    jitter = float(np.max(np.abs(dt - h)))
    warnings.warn(
        f"{trial.source}: irregular sampling (period {h:g} s +- {jitter:.3g} s) resampled to a uniform "
        f"{h:g} s grid; command reversals move to the grid, which biases omega_n and zeta (the gear's fast "
        "time constant is about 0.13 s): log at a fixed rate", ResampledTrialWarning, stacklevel=3)
    return Trial(t=t, delta_cmd=trial.delta_cmd[idx], source=f"{trial.source} (resampled to {h:g} s)", **cols)


def noise_sigma(y: np.ndarray) -> float:
    """
    Robust estimate of the white measurement noise on a smooth sampled signal ``y``.

    The second difference of white noise of variance s^2 has variance 6 s^2, while a smooth signal's
    second difference is small at 10 Hz; the median absolute deviation keeps transients out.
    """
    d = y[2:] - 2.0 * y[1:-1] + y[:-2]
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(6.0))


def _regressions(trial: Trial, params: ModelParams, window_s: float, forgetting: float,
                 coupling: str = "structured", bias_compensation: bool = True) -> dict[str, RegressionResult]:
    h = trial.sample_period_s
    m = round(window_s / h) + 1
    if m < 5:
        raise IdentificationError(f"window {window_s} s holds fewer than 5 samples at {h:g} s")
    if len(trial) < m + 3:
        raise IdentificationError(
            f"{trial.source}: too short: {trial.duration_s:.1f} s, needs several {window_s:g} s windows")
    w, dw, ddw = _window(m)
    t_w = (m - 1) * h
    w_h = w * h
    dw_h = dw * (h / t_w)
    ddw_h = ddw * (h / t_w**2)

    def integ(kernel: np.ndarray, signal: np.ndarray) -> np.ndarray:
        # integral over each window of kernel * signal (trapezoid; the kernels vanish at both ends)
        return np.correlate(signal, kernel, mode="valid")

    def var(kernel: np.ndarray, sample_var: np.ndarray | float) -> np.ndarray:
        # variance of integ(kernel, noise) per row for white noise of the given per-sample variance
        sample_var = np.broadcast_to(np.asarray(sample_var, dtype=np.float64), trial.t.shape)
        return np.correlate(sample_var, kernel * kernel, mode="valid")

    thrust = params.k_thrust * trial.n**2
    tau_u = thrust * np.cos(trial.delta)
    tau_v = thrust * np.sin(trial.delta)
    tau_r = tau_v * 0.5 * params.length_m
    u, v, r, delta = trial.u, trial.v, trial.r, trial.delta
    delta_r = _slew_limited_command(trial, params)
    t_end = trial.t[m - 1:]
    rows = t_end.size
    if bias_compensation:
        su2, sv2, sr2, sd2 = (noise_sigma(x) ** 2 for x in (u, v, r, delta))
    else:
        su2 = sv2 = sr2 = sd2 = 0.0
    # noise variances of the thrust components from the propulsion-angle noise (first order)
    var_tau_u = (thrust * np.sin(delta)) ** 2 * sd2
    var_tau_v = (thrust * np.cos(delta)) ** 2 * sd2
    var_tau_r = var_tau_v * (0.5 * params.length_m) ** 2
    none = np.zeros(3)
    gear_cross = rows * sd2 * np.array([float(np.sum(ddw_h * dw_h)), -float(np.sum(ddw_h * w_h)), 0.0])
    # spec: lhs, regressor columns, labels, per-row noise variance of each column, E[lhs noise x column
    # noise] summed over rows (only the gear has one: its lhs and omega_n^2 column share delta's noise)
    specs = {
        "surge": (-integ(dw_h, u), [-integ(w_h, u), integ(w_h, v * r), integ(w_h, tau_u)],
                  ("d11/m11", "m22/m11", "1/m11"),
                  [var(w_h, su2), var(w_h, sv2 * r**2 + v**2 * sr2), var(w_h, var_tau_u)], none),
        "steering_gear": (integ(ddw_h, delta), [integ(dw_h, delta), -integ(w_h, delta), integ(w_h, delta_r)],
                          ("2*zeta*omega_n", "omega_n^2", "K*omega_n^2"),
                          [var(dw_h, sd2), var(w_h, sd2), np.zeros(rows)],
                          gear_cross),
    }
    if coupling == "free":
        specs["sway"] = (-integ(dw_h, v), [-integ(w_h, v), integ(w_h, u * r), integ(w_h, tau_v)],
                         ("d22/m22", "-m11/m22", "1/m22"),
                         [var(w_h, sv2), var(w_h, su2 * r**2 + u**2 * sr2), var(w_h, var_tau_v)], none)
        specs["yaw"] = (-integ(dw_h, r), [-integ(w_h, r), integ(w_h, u * v), integ(w_h, tau_r)],
                        ("d33/m33", "(m11-m22)/m33", "1/m33"),
                        [var(w_h, sr2), var(w_h, su2 * v**2 + u**2 * sv2), var(w_h, var_tau_r)], none)
    out = _solve(specs, trial.source, forgetting, t_end)
    if coupling == "free":
        return out
    # structured: the Coriolis terms of sway and yaw carry masses already identified upstream
    m11 = 1.0 / out["surge"].theta[2] if out["surge"].theta[2] > 0.0 else math.nan
    force_v = tau_v - m11 * u * r
    var_force_v = var_tau_v + m11**2 * (su2 * r**2 + u**2 * sr2)
    out.update(_solve({"sway": (-integ(dw_h, v), [-integ(w_h, v), integ(w_h, force_v)], ("d22/m22", "1/m22"),
                                [var(w_h, sv2), var(w_h, var_force_v)], none[:2])},
                      trial.source, forgetting, t_end))
    m22 = 1.0 / out["sway"].theta[1] if out["sway"].theta[1] > 0.0 else math.nan
    moment_r = tau_r + (m11 - m22) * u * v
    var_moment_r = var_tau_r + (m11 - m22) ** 2 * (su2 * v**2 + u**2 * sv2)
    out.update(_solve({"yaw": (-integ(dw_h, r), [-integ(w_h, r), integ(w_h, moment_r)], ("d33/m33", "1/m33"),
                               [var(w_h, sr2), var(w_h, var_moment_r)], none[:2])},
                      trial.source, forgetting, t_end))
    return out


def _solve(specs: dict, source: str, forgetting: float, t_end: np.ndarray) -> dict[str, RegressionResult]:
    out = {}
    for name, (lhs, cols, labels, col_var, lhs_cross) in specs.items():
        phi = np.column_stack(cols)
        if not np.all(np.isfinite(phi)):
            raise IdentificationError(f"{source}: {name} regression: upstream masses are not physical")
        try:
            theta, hist, cond = recursive_least_squares(phi, lhs, forgetting)
        except IdentificationError as exc:
            raise IdentificationError(f"{source}: {name} regression: {exc}") from exc
        if cond > COND_FAIL or not np.all(np.isfinite(theta)):
            raise IdentificationError(
                f"{source}: {name} regression is singular (condition number {cond:.3g}): the data "
                "do not excite it; use a zig-zag from rest (an acceleration run into the zig-zag)")
        if cond > COND_WARN:
            warnings.warn(
                f"{source}: {name} regression is ill-conditioned (condition number {cond:.3g} > "
                f"{COND_WARN:g}); its estimate is unreliable", IllConditionedWarning, stacklevel=3)
        theta_rls = theta
        # the RLS estimate with forgetting weighs row k by lambda^(rows-1-k); compensate alike
        weights = forgetting ** np.arange(lhs.size - 1, -1, -1, dtype=np.float64)
        noise_var = np.array([float(np.sum(weights * c)) for c in col_var])
        cross = np.asarray(lhs_cross, dtype=np.float64) * (float(np.sum(weights)) / lhs.size)
        theta = _bias_compensated(phi * np.sqrt(weights)[:, None], lhs * np.sqrt(weights), noise_var, cross,
                                  theta_rls)
        resid = lhs - phi @ theta
        rms = float(np.sqrt(np.mean(resid**2)))
        out[name] = RegressionResult(name, labels, theta, hist, t_end, cond, rms, theta_rls)
    return out


def _bias_compensated(phi: np.ndarray, lhs: np.ndarray, noise_var: np.ndarray, lhs_cross: np.ndarray,
                      theta_rls: np.ndarray) -> np.ndarray:
    """
    Bias-compensated least squares: theta = (Phi'Phi - N)^-1 (Phi'y - c).

    ``N`` (diagonal, ``noise_var``) is the summed noise variance of each regressor column and ``c``
    (``lhs_cross``) the summed covariance of the left-hand side's noise with each column's. This removes
    the errors-in-variables attenuation of equation-error least squares; if the compensated normal
    matrix is not positive definite (noise overestimated) the RLS estimate is kept.
    """
    if not np.any(noise_var) and not np.any(lhs_cross):
        return theta_rls
    scale = np.sqrt(np.sum(phi * phi, axis=0))
    a = (phi.T @ phi - np.diag(noise_var)) / np.outer(scale, scale)
    b = (phi.T @ lhs - lhs_cross) / scale
    try:
        np.linalg.cholesky(a)
    except np.linalg.LinAlgError:
        return theta_rls
    return np.linalg.solve(a, b) / scale


def _params_from_regressions(reg: dict[str, RegressionResult], prior: ModelParams, source: str
                             ) -> tuple[ModelParams, dict[str, float]]:
    a_u, c_u, b_u = reg["surge"].theta
    a_v, b_v = reg["sway"].theta[0], reg["sway"].theta[-1]
    a_r, b_r = reg["yaw"].theta[0], reg["yaw"].theta[-1]
    c1, c0, b0 = reg["steering_gear"].theta
    values = {}
    for name, gain in (("surge", b_u), ("sway", b_v), ("yaw", b_r)):
        if not gain > 0.0:
            raise IdentificationError(
                f"{source}: {name} regression gives a non-positive input gain {gain:.3g}: the data are "
                "not exciting enough, the inputs delta and n are wrong, or unmodelled forces (wind, "
                "current, waves) dominate; identify from a zig-zag from rest in calm water")
    values["m11"], values["d11"] = 1.0 / b_u, a_u / b_u
    values["m22"], values["d22"] = 1.0 / b_v, a_v / b_v
    values["m33"], values["d33"] = 1.0 / b_r, a_r / b_r
    if not (c0 > 0.0 and c1 > 0.0 and b0 > 0.0):
        raise IdentificationError(
            f"{source}: steering gear regression is not physical (2 zeta omega_n = {c1:.3g}, omega_n^2 = "
            f"{c0:.3g}, K omega_n^2 = {b0:.3g}): the command delta_cmd does not excite the gear")
    values["omega_n"] = math.sqrt(c0)
    values["zeta"] = c1 / (2.0 * values["omega_n"])
    values["gain_k"] = b0 / c0
    for name in ("d11", "d22", "d33"):
        if not values[name] > 0.0:
            raise IdentificationError(
                f"{source}: identified {name} = {values[name]:.3g} is not positive: the data are not "
                "exciting enough")
    m11, m22, m33 = values["m11"], values["m22"], values["m33"]
    check = {"m22/m11": float(c_u), "m22/m11 implied": m22 / m11}
    if reg["sway"].theta.size == 3:
        check.update({"-m11/m22": float(reg["sway"].theta[1]), "-m11/m22 implied": -m11 / m22})
    if reg["yaw"].theta.size == 3:
        check.update({"(m11-m22)/m33": float(reg["yaw"].theta[1]),
                      "(m11-m22)/m33 implied": (m11 - m22) / m33})
    try:
        params = prior.replace(**values)
    except Exception as exc:
        raise IdentificationError(f"{source}: identified parameters out of range: {exc}") from exc
    return params, check


class _OutputErrorModel:
    """
    Re-simulates a trial with the dynamics kernels; residuals of u, v, r, delta, psi for least_squares.

    The decision vector is ``[log m11, log d11, log m22, log d22, log m33, log d33, log omega_n,
    log zeta, log K, u0, v0, r0, delta0, psi_offset]``: the initial state is estimated with the
    parameters (a noisy first sample would otherwise bias them), the gear starting in equilibrium
    (delta_r0 = delta0 / K, delta_dot0 = 0), and a constant heading offset absorbs the first heading
    sample's noise. Residuals are divided by per-output scales (the output's spread, then the residual
    RMS of the previous pass: maximum likelihood for white noise of unknown variance per output).
    """

    OUTPUTS = (U, V, R, DELTA, PSI)
    OUTPUT_NAMES = ("u", "v", "r", "delta", "psi")

    def __init__(self, trial: Trial, prior: ModelParams, max_step_s: float = OE_MAX_STEP_S):
        self.trial = trial
        self.prior = prior
        h = trial.sample_period_s
        self.substeps = max(1, math.ceil(h / max_step_s - 1e-9))
        self.h = h / self.substeps
        k = len(trial) - 1
        self.delta_cmd = np.repeat(trial.delta_cmd[:-1], self.substeps)
        t_fine = trial.t[0] + self.h * np.arange(1, k * self.substeps + 1)
        self.n_cmd = np.interp(t_fine, trial.t, trial.n)
        s0 = np.zeros(STATE_SIZE)
        s0[:6] = [trial.x[0], trial.y[0], trial.psi[0], trial.u[0], trial.v[0], trial.r[0]]
        s0[DELTA] = trial.delta[0]
        s0[N] = trial.n[0]
        self.s0 = s0
        self.out = np.empty((k * self.substeps + 1, STATE_SIZE))
        self.measured = np.column_stack([trial.u, trial.v, trial.r, trial.delta, trial.psi])
        spread = np.std(self.measured, axis=0)
        self.spread = np.where(spread > 0.0, spread, 1.0)
        self.scale = self.spread.copy()
        self.packed = prior.to_array()
        self._pidx = [PARAM_ORDER.index(name) for name in IDENTIFIED]

    def initial_guess(self, params: ModelParams) -> np.ndarray:
        return np.concatenate([
            np.log([getattr(params, name) for name in IDENTIFIED]),
            self.s0[[U, V, R, DELTA]], [0.0],
        ])

    def params_from(self, x: np.ndarray) -> ModelParams:
        return self.prior.replace(**dict(zip(IDENTIFIED, np.exp(x[:9]).tolist(), strict=True)))

    def simulate_x(self, x: np.ndarray) -> np.ndarray:
        """Full states at the sample times for decision vector ``x`` (heading offset applied)."""
        packed = self.packed.copy()
        packed[self._pidx] = np.exp(x[:9])
        s0 = self.s0.copy()
        s0[[U, V, R, DELTA]] = x[9:13]
        s0[DELTA_R] = x[12] / packed[self._pidx[8]]
        s0[DELTA_DOT] = 0.0
        simulate_series(s0, self.delta_cmd, self.n_cmd, float(self.trial.t[0]), self.h, packed, 0, self.out)
        sim = self.out[:: self.substeps].copy()
        sim[:, PSI] += x[13]
        return sim

    def residuals(self, x: np.ndarray) -> np.ndarray:
        sim = self.simulate_x(x)[:, self.OUTPUTS]
        res = (sim - self.measured) / self.scale
        if not np.all(np.isfinite(res)):
            return np.full(res.size, 1.0e6)
        return res.ravel(order="F")

    def reweight(self, x: np.ndarray) -> np.ndarray:
        """Set the scales to the residual RMS per output (floored at 1e-4 of its spread); return the RMS."""
        sim = self.simulate_x(x)[:, self.OUTPUTS]
        rms = np.sqrt(np.mean((sim - self.measured) ** 2, axis=0))
        self.scale = np.maximum(rms, OE_SCALE_FLOOR * self.spread)
        return rms


def nrmse(simulated: np.ndarray, measured: np.ndarray) -> float:
    """Normalised RMS error: RMS(simulated - measured) / std(measured) (0 is a perfect fit)."""
    spread = float(np.std(measured))
    err = float(np.sqrt(np.mean((simulated - measured) ** 2)))
    return err / spread if spread > 0.0 else math.inf if err > 0.0 else 0.0


def _fit_quality(sim: np.ndarray, trial: Trial) -> dict[str, float]:
    return {
        "u": nrmse(sim[:, U], trial.u), "v": nrmse(sim[:, V], trial.v),
        "r": nrmse(sim[:, R], trial.r), "delta": nrmse(sim[:, DELTA], trial.delta),
    }


def identify(trial: Trial, prior: ModelParams | None = None, refine: bool = True, forgetting: float = 1.0,
             window_s: float = DEFAULT_WINDOW_S, coupling: str = "structured", bias_compensation: bool = True
             ) -> IdentificationResult:
    """
    Identify m11, d11, m22, d22, m33, d33, omega_n, zeta, K from a trial.

    Parameters
    ----------
    trial : Trial
        A zig-zag from rest is the intended input (Sect. III-C); any trial that excites surge, sway,
        yaw and the steering gear works. Irregular sampling is resampled to a uniform grid.
    prior : ModelParams, optional
        Supplies the given L, k_T and the actuator limits (defaults: the paper's).
    refine : bool
        Run the output-error refinement after RLS (default).
    forgetting : float
        RLS forgetting factor lambda in (0, 1]; 1 is ordinary (growing-memory) least squares.
    window_s : float
        Length of the modulating window [s].
    coupling : {"structured", "free"}
        ``"free"`` estimates the Coriolis coefficient of every subsystem freely (the paper's three
        independent MISO regressions). ``"structured"`` (default) estimates surge freely, then writes
        the sway and yaw Coriolis terms with the masses already found (m11 for sway, m11 and m22 for
        yaw): in sway, u r and tau_v are nearly collinear (their difference is the small d22 v), so
        with noisy data the free regression breaks down (errors in variables).
    bias_compensation : bool
        Correct the RLS estimate for the noise on its regressors (errors in variables), with the noise
        of u, v, r, delta estimated from the data (:func:`noise_sigma`) (default). Without it the RLS
        estimate of m22, m33, d33, omega_n, zeta is biased by tens of percent at the issue's noise.

    Raises
    ------
    IdentificationError
        Too short or unexciting data, a singular regression, unphysical estimates.

    Warns
    -----
    IllConditionedWarning
        A regression's condition number exceeds :data:`COND_WARN`.
    """
    prior = prior or ModelParams()
    if len(trial) < MIN_SAMPLES:
        raise IdentificationError(f"{trial.source}: too short: {len(trial)} samples (at least {MIN_SAMPLES})")
    trial = trial.validated().unwrapped()
    if trial.sample_period_s > MAX_SAMPLE_PERIOD_S:
        raise IdentificationError(
            f"{trial.source}: sampled every {trial.sample_period_s:g} s, too coarse for the model's time "
            f"constants (0.13-0.3 s); identification needs at most {MAX_SAMPLE_PERIOD_S:g} s "
            "(10 Hz is usual)")
    trial = _uniform(trial)
    if not (math.isfinite(window_s) and window_s > 0.0):
        raise IdentificationError(f"window_s must be > 0, got {window_s!r}")
    if trial.duration_s < MIN_WINDOWS * window_s:
        raise IdentificationError(
            f"{trial.source}: too short: {trial.duration_s:.1f} s, identification needs at least "
            f"{MIN_WINDOWS * window_s:g} s ({MIN_WINDOWS} modulating windows of {window_s:g} s)")
    if np.ptp(trial.delta_cmd) <= 0.0 or np.ptp(trial.delta) < math.radians(0.5):
        raise IdentificationError(
            f"{trial.source}: unexciting data: the propulsion angle command (column 'delta_cmd_rad') "
            "does not vary; use a zig-zag test")
    if np.ptp(trial.u) < 0.05 * max(float(np.max(np.abs(trial.u))), 1e-9):
        raise IdentificationError(
            f"{trial.source}: unexciting data: surge speed (column 'u_mps') barely varies, so m11 cannot be "
            "separated from d11; start the zig-zag from rest")
    if coupling not in ("structured", "free"):
        raise IdentificationError(f"coupling must be 'structured' or 'free', got {coupling!r}")
    regressions = _regressions(trial, prior, window_s, forgetting, coupling, bias_compensation)
    rls_params, check = _params_from_regressions(regressions, prior, trial.source)
    oe = _OutputErrorModel(trial, prior)
    x = oe.initial_guess(rls_params)
    params = rls_params
    message = ""
    std_percent: dict[str, float] = {}
    if refine:
        from scipy.optimize import least_squares

        for k in range(OE_PASSES):
            # the first pass only has to find the residual scales; the last one converges tightly
            tol = 1e-10 if k == OE_PASSES - 1 else 1e-6
            sol = least_squares(oe.residuals, x, method="trf", diff_step=1e-7, xtol=tol, ftol=tol,
                                gtol=tol, max_nfev=100 * x.size)
            if not np.all(np.isfinite(sol.x)):
                raise IdentificationError(f"{trial.source}: output-error refinement diverged: {sol.message}")
            x = sol.x
            oe.reweight(x)
            message = str(sol.message)
        # Gauss-Newton covariance of the log-parameters: their standard deviations are relative errors
        jac = sol.jac
        dof = max(sol.fun.size - x.size, 1)
        s2 = float(np.sum(sol.fun**2)) / dof
        try:
            cov = np.linalg.inv(jac.T @ jac) * s2
            std = np.sqrt(np.clip(np.diag(cov)[:9], 0.0, None))
            std_percent = {name: 100.0 * float(sd) for name, sd in zip(IDENTIFIED, std, strict=True)}
        except np.linalg.LinAlgError:
            std_percent = dict.fromkeys(IDENTIFIED, math.inf)
        try:
            params = oe.params_from(x)
        except Exception as exc:
            raise IdentificationError(
                f"{trial.source}: output-error refinement left the valid parameter range: {exc}") from exc
    sim = oe.simulate_x(x)
    rms = np.sqrt(np.mean((sim[:, list(oe.OUTPUTS)] - oe.measured) ** 2, axis=0))
    return IdentificationResult(
        params=params, rls_params=rls_params, refined=refine, regressions=regressions,
        nrmse=_fit_quality(sim, trial),
        condition_numbers={k: v.condition_number for k, v in regressions.items()},
        coriolis_check=check, std_percent=std_percent,
        residual_rms=dict(zip(oe.OUTPUT_NAMES, rms.tolist(), strict=True)),
        simulated=sim, trial=trial, optimizer_message=message,
    )


def relative_errors(identified: ModelParams, truth: ModelParams) -> dict[str, float]:
    """Relative error (identified - truth) / truth of each identified parameter, in percent."""
    return {name: 100.0 * (getattr(identified, name) / getattr(truth, name) - 1.0) for name in IDENTIFIED}
