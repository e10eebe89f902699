"""
Figures of the maneuver tests and of identification, after the paper's Fig. 7-9 (matplotlib, Agg).

Figures are drawn on :class:`matplotlib.figure.Figure` with the Agg canvas, so no global backend is
touched and nothing needs a display. Positions are drawn as mariners read them: east to the right,
north up; angles in degrees.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .dynamics import DELTA, PSI, R, U, V
from .identification import IdentificationResult
from .maneuvers import TurningResult, ZigZagResult
from .validation import ValidationResult

#: Time span of the detail panels (propulsion angle and heading) of the identification sheet [s].
DETAIL_WINDOW_S = 120.0


def _figure(rows: int, cols: int, size: tuple[float, float]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path


def plot_turning(result: TurningResult, path: str | Path) -> Path:
    """Fig. 9 style: the track (east, north) and the time series of u, v, r, delta."""
    tr = result.trial
    fig, ax = _figure(2, 2, (11.0, 7.5))
    track = ax[0, 0]
    track.plot(tr.y, tr.x, lw=1.2)
    track.plot(tr.y[0], tr.x[0], "go", label="start")
    t0, t1 = result.steady_window_s
    sel = (tr.t >= t0) & (tr.t <= t1)
    track.plot(tr.y[sel], tr.x[sel], "r-", lw=2.0, label="steady revolution")
    track.set_aspect("equal", adjustable="datalim")
    track.set_xlabel("east [m]")
    track.set_ylabel("north [m]")
    track.set_title(f"turning test {result.delta_deg:g} deg at {result.rpm:g} r/min: "
                    f"D = {result.turning_diameter_m:.2f} m")
    track.legend(loc="best")
    speeds = ax[0, 1]
    speeds.plot(tr.t, tr.u, label="u [m/s]")
    speeds.plot(tr.t, tr.v, label="v [m/s]")
    speeds.set_xlabel("t [s]")
    speeds.legend(loc="best")
    speeds.set_title(f"steady u = {result.surge_mps:.3f} m/s, v = {result.sway_mps:.3f} m/s")
    yaw = ax[1, 0]
    yaw.plot(tr.t, np.degrees(tr.r))
    yaw.set_xlabel("t [s]")
    yaw.set_ylabel("r [deg/s]")
    yaw.set_title(f"steady r = {result.yaw_rate_deg_s:.3f} deg/s")
    angle = ax[1, 1]
    angle.plot(tr.t, np.degrees(tr.delta_cmd), "--", label="delta_r (command)")
    angle.plot(tr.t, np.degrees(tr.delta), label="delta")
    angle.set_xlim(0.0, min(30.0, tr.t[-1]))
    angle.set_xlabel("t [s]")
    angle.set_ylabel("propulsion angle [deg]")
    angle.legend(loc="best")
    return _save(fig, path)


def plot_zigzag(result: ZigZagResult, path: str | Path) -> Path:
    """Fig. 8(a) style: commanded and actual propulsion angle and heading change; u, v, r below."""
    tr = result.trial
    fig, ax = _figure(2, 1, (11.0, 7.0))
    top = ax[0, 0]
    top.plot(tr.t, np.degrees(tr.delta_cmd), "--", label="delta_cmd (setpoint) [deg]")
    top.plot(tr.t, np.degrees(tr.delta), label="delta [deg]")
    top.plot(tr.t, np.degrees(tr.psi - tr.psi[0]), label="heading change [deg]")
    top.set_xlabel("t [s]")
    top.set_title(f"zig-zag {result.delta_deg:g}/{result.heading_switch_deg:g} at {result.rpm:g} r/min: "
                  f"overshoots {result.first_overshoot_deg:.2f}, {result.second_overshoot_deg:.2f} deg, "
                  f"period {result.period_s:.2f} s")
    top.legend(loc="best")
    bottom = ax[1, 0]
    bottom.plot(tr.t, tr.u, label="u [m/s]")
    bottom.plot(tr.t, tr.v, label="v [m/s]")
    bottom.plot(tr.t, np.degrees(tr.r), label="r [deg/s]")
    bottom.set_xlabel("t [s]")
    bottom.legend(loc="best")
    return _save(fig, path)


def _physical_histories(result: IdentificationResult) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Map the RLS coefficient histories to the physical parameters' running estimates."""
    reg = result.regressions
    out = {}
    with np.errstate(divide="ignore", invalid="ignore"):
        s = reg["surge"]
        out["m11"] = (s.history_t, 1.0 / s.history[:, 2])
        out["d11"] = (s.history_t, s.history[:, 0] / s.history[:, 2])
        s = reg["sway"]
        out["m22"] = (s.history_t, 1.0 / s.history[:, -1])
        out["d22"] = (s.history_t, s.history[:, 0] / s.history[:, -1])
        s = reg["yaw"]
        out["m33"] = (s.history_t, 1.0 / s.history[:, -1])
        out["d33"] = (s.history_t, s.history[:, 0] / s.history[:, -1])
        g = reg["steering_gear"]
        wn = np.sqrt(np.abs(g.history[:, 1]))
        out["omega_n"] = (g.history_t, wn)
        out["zeta"] = (g.history_t, g.history[:, 0] / (2.0 * wn))
        out["gain_k"] = (g.history_t, g.history[:, 2] / g.history[:, 1])
    return out


def _comparison(ax, tr, sim: np.ndarray) -> None:
    """Draw data against re-simulation on a (3, 2) grid of axes (Fig. 8 (c) and (d))."""
    angles = ax[0, 0]
    angles.plot(tr.t, np.degrees(tr.delta_cmd), "k--", lw=0.8, label="delta_r")
    angles.plot(tr.t, np.degrees(tr.delta), lw=1.0, label="delta data")
    angles.plot(tr.t, np.degrees(sim[:, DELTA]), lw=1.0, label="delta model")
    angles.set_ylabel("propulsion angle [deg]")
    angles.set_xlabel("t [s]")
    angles.legend(loc="best")
    window = min(float(tr.t[-1]), float(tr.t[0]) + DETAIL_WINDOW_S)
    angles.set_xlim(float(tr.t[0]), window)
    angles.set_title(f"Fig. 8(c): propulsion angle (first {window - tr.t[0]:.0f} s)")
    heading = ax[0, 1]
    heading.plot(tr.t, np.degrees(tr.psi - tr.psi[0]), lw=1.0, label="data")
    heading.plot(tr.t, np.degrees(sim[:, PSI] - tr.psi[0]), lw=1.0, label="model")
    heading.set_ylabel("heading change [deg]")
    heading.set_xlabel("t [s]")
    heading.legend(loc="best")
    heading.set_xlim(float(tr.t[0]), window)
    shown = np.degrees(np.concatenate([tr.psi, sim[:, PSI]])[np.tile(tr.t <= window, 2)] - tr.psi[0])
    pad = 0.05 * max(float(np.ptp(shown)), 1.0)
    heading.set_ylim(float(shown.min()) - pad, float(shown.max()) + pad)
    heading.set_title(f"heading (first {window - tr.t[0]:.0f} s)")
    series = ((ax[1, 0], U, "u", "u [m/s]", 1.0), (ax[1, 1], V, "v", "v [m/s]", 1.0),
              (ax[2, 0], R, "r", "r [deg/s]", 180.0 / math.pi))
    for axis, idx, name, label, scale in series:
        axis.plot(tr.t, getattr(tr, name) * scale, lw=0.8, label="data")
        axis.plot(tr.t, sim[:, idx] * scale, lw=1.0, label="model")
        axis.set_ylabel(label)
        axis.set_xlabel("t [s]")
        axis.legend(loc="best")
    ax[1, 0].set_title("Fig. 8(d): state quantities")
    err = ax[2, 1]
    err.plot(tr.t, np.degrees(sim[:, PSI] - tr.psi), lw=1.0)
    err.set_ylabel("heading error model - data [deg]")
    err.set_xlabel("t [s]")


def plot_validation(trial, validation: ValidationResult, path: str | Path, title: str = "") -> Path:
    """Fig. 8/9 style: a trial against its re-simulation, with the paper's error figures in the title."""
    fig, ax = _figure(3, 2, (13.0, 10.5))
    _comparison(ax, trial.unwrapped(), validation.simulated)
    v = validation.summary()
    text = (f"{title or trial.source}: heading error rms {v['heading_rms_error_deg']:.3f} deg, max "
            f"{v['heading_max_error_deg']:.3f} deg")
    if math.isfinite(v["max_peak_time_error_s"]):
        text += f"; steering-cycle timing error max {v['max_peak_time_error_s']:.3f} s"
    fig.suptitle(text)
    return _save(fig, path)


def plot_identification(result: IdentificationResult, validation: ValidationResult | None, path: str | Path
                        ) -> Path:
    """
    Fig. 7 and 8 in one sheet: the RLS identification curves (each parameter's running estimate,
    relative to the final value), and the re-simulated trial against the data (propulsion angle,
    heading, u, v, r).
    """
    tr = result.trial
    sim = result.simulated if validation is None else validation.simulated
    fig, ax = _figure(4, 2, (13.0, 14.0))
    curves = ax[0, 0]
    final = result.params
    for name, (t, values) in _physical_histories(result).items():
        ref = getattr(final, name)
        curves.plot(t, values / ref, lw=1.0, label=name)
    curves.set_ylim(0.5, 1.5)
    curves.set_xlabel("t [s]")
    curves.set_ylabel("RLS running estimate / identified value")
    curves.set_title("identification curves (Fig. 7)")
    curves.legend(loc="best", ncol=3, fontsize="small")
    text = ax[0, 1]
    text.axis("off")
    lines = [f"{k:>8s} = {v:12.4g}" for k, v in result.summary().items() if isinstance(v, float)]
    lines += [f"NRMSE {k}: {v:.4f}" for k, v in result.nrmse.items()]
    if validation is not None:
        lines.append(f"heading error rms {validation.heading_rms_error_deg:.3f} deg, "
                     f"max {validation.heading_max_error_deg:.3f} deg")
        if validation.peak_time_errors_s.size:
            lines.append(f"max cycle timing error {np.max(np.abs(validation.peak_time_errors_s)):.3f} s")
    text.text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=9)
    text.set_title("refined (output error)" if result.refined else "RLS only")
    _comparison(ax[1:], tr, sim)
    return _save(fig, path)
