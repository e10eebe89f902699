"""
``usv-cas maneuver`` and ``usv-cas identify``: the model's sub-commands (registered by usv_bringup.cli).

- ``usv-cas maneuver turning --delta-deg 10 --rpm 2860 [--duration-s 300] [--json] [--out trial.csv]
  [--plot turning.png]``: turning test; ``--json`` prints turning_diameter_m, surge_mps, sway_mps,
  yaw_rate_deg_s (steady values).
- ``usv-cas maneuver zigzag --delta-deg 10 --rpm 2860 [--duration-s 600] ...``: zig-zag test from rest;
  ``--json`` prints first_overshoot_deg, second_overshoot_deg, period_s.
  Both take ``--noise`` (the issue's sensor noise on the written trial) with ``--seed``, ``--params``,
  ``--disturbance`` and ``--sample-hz``.
- ``usv-cas identify TRIAL [--json] [--out params.yaml] [--plot fit.png] [--no-refine] [--forgetting F]``:
  identification from a trial CSV or a rosbag2 MCAP bag; ``--json`` prints m11, d11, m22, d22, m33, d33,
  omega_n, zeta, K and ``nrmse`` {u, v, r, delta}.
- ``usv-cas validate-model TRIAL [--params params.yaml] [--json] [--plot cmp.png]``: re-simulation of a
  trial and the paper's validation errors (steering-cycle timing, heading; Table 1 for a turn).

Bad input gives one line on stderr (``usv-cas <command>: error: ...``) and exit status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from typing import Any

from .errors import UsvModelError

EXIT_BAD_INPUT = 2


def _fail(command: str, message: str) -> int:
    print(f"usv-cas {command}: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _json_value(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_value(v) for k, v in value.items()}
    return value


def _print_json(data: dict) -> None:
    print(json.dumps(_json_value(data), indent=2, allow_nan=False))


def _load_params(path: str | None):
    from .params import ModelParams

    return ModelParams() if path is None else ModelParams.load(path)


def _add_maneuver_options(p: argparse.ArgumentParser, duration: float) -> None:
    p.add_argument("--delta-deg", type=float, required=True, help="propulsion angle command [deg]")
    if duration > 400.0:
        p.add_argument("--rpm", type=float, required=True, help="thruster speed [r/min]")
    else:
        speed = p.add_mutually_exclusive_group(required=True)
        speed.add_argument("--rpm", type=float, help="thruster speed [r/min]")
        speed.add_argument("--surge-mps", type=float,
                           help="instead of --rpm: the thruster speed whose steady turning surge is this "
                                "[m/s] (Table 1 quotes 5.48 m/s)")
    p.add_argument("--duration-s", type=float, default=duration,
                   help=f"run length [s] (default {duration:g})")
    p.add_argument("--sample-hz", type=float, default=10.0, help="sample rate of the trial [Hz] (default 10)")
    p.add_argument("--params", metavar="YAML", help="model parameters (default: the paper's Lanxin USV)")
    p.add_argument("--disturbance", choices=("none", "paper"), default="none",
                   help="environmental disturbance, eq. (27) (default none)")
    p.add_argument("--noise", action="store_true",
                   help="add sensor noise to the written trial (sigma: position 0.5 m, u and v 0.02 m/s, "
                        "r 0.2 deg/s, delta 0.2 deg)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--out", metavar="CSV", help="write the trial CSV (NED, SI)")
    p.add_argument("--plot", metavar="PNG", help="write a figure")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``maneuver`` and ``identify`` to the ``usv-cas`` parser."""
    man = subparsers.add_parser("maneuver", help="run a turning or zig-zag test on the model",
                                description="Standard maneuvering trials on the podded USV model.")
    kinds = man.add_subparsers(dest="maneuver", metavar="KIND", required=True)
    turning = kinds.add_parser("turning", help="turning test: steady straight, then a held command")
    _add_maneuver_options(turning, 300.0)
    turning.set_defaults(func=run_turning)
    zigzag = kinds.add_parser("zigzag", help="zig-zag test from rest (acceleration run into the zig-zag)")
    _add_maneuver_options(zigzag, 600.0)
    zigzag.add_argument("--heading-deg", type=float, default=None,
                        help="heading change that reverses the command [deg] (default: --delta-deg)")
    zigzag.set_defaults(func=run_zigzag)

    ident = subparsers.add_parser(
        "identify", help="identify the model from a trial (RLS, then output-error refinement)",
        description="Identify m11, d11, m22, d22, m33, d33 (eq. 6) and omega_n, zeta, K (eq. 8) from a "
                    "trial CSV or a rosbag2 MCAP bag with OwnShipState and PodCommand.")
    ident.add_argument("trial", metavar="TRIAL", help="trial CSV, or a bag directory / .mcap file")
    ident.add_argument("--json", action="store_true", help="print the result as one JSON object")
    ident.add_argument("--out", metavar="YAML", help="write the identified parameters")
    ident.add_argument("--plot", metavar="PNG", help="write the identification figure (Fig. 7/8)")
    ident.add_argument("--no-refine", action="store_true", help="stop after RLS (no output-error refinement)")
    ident.add_argument("--forgetting", type=float, default=1.0, metavar="F",
                       help="RLS forgetting factor in (0, 1] (default 1)")
    ident.add_argument("--prior", metavar="YAML", help="parameters supplying L, k_T and the limits")
    ident.add_argument("--namespace", default=None, help="vessel namespace in a bag, e.g. /usv")
    ident.add_argument("--compare", metavar="YAML",
                       help="reference parameters: also print each identified one's error against them [%%]")
    ident.set_defaults(func=run_identify)

    val = subparsers.add_parser(
        "validate-model", help="re-simulate a trial with given parameters and report the paper's errors",
        description="Re-simulate a trial (CSV or bag) under its recorded inputs and report the "
                    "steering-cycle timing [s] and heading [deg] errors (Sect. III-D); for a turning trial "
                    "also the Table 1 measures of trial and model.")
    val.add_argument("trial", metavar="TRIAL", help="trial CSV, or a bag directory / .mcap file")
    val.add_argument("--params", metavar="YAML", help="model parameters (default: the paper's Lanxin USV)")
    val.add_argument("--namespace", default=None, help="vessel namespace in a bag, e.g. /usv")
    val.add_argument("--json", action="store_true", help="print the errors as one JSON object")
    val.add_argument("--plot", metavar="PNG", help="write the comparison figure (Fig. 8/9)")
    val.set_defaults(func=run_validate)


def _maneuver_common(args: argparse.Namespace, result, command: str) -> int:
    from .trial import SensorNoise

    trial = result.trial.with_noise(SensorNoise(), seed=args.seed) if args.noise else result.trial
    if args.out:
        trial.write_csv(args.out)
    if args.plot:
        from . import plots

        if command == "turning":
            plots.plot_turning(result, args.plot)
        else:
            plots.plot_zigzag(result, args.plot)
    if args.json:
        _print_json(result.summary())
    else:
        for key, value in result.summary().items():
            print(f"{key}: {value:.4f}")
    return 0


def run_turning(args: argparse.Namespace) -> int:
    """Run ``usv-cas maneuver turning``."""
    from .maneuvers import thruster_speed_for_turning_surge, turning_test

    try:
        params = _load_params(args.params)
        if args.rpm is None:
            args.rpm = thruster_speed_for_turning_surge(args.delta_deg, args.surge_mps, params)
            print(f"thruster speed for a steady turning surge of {args.surge_mps} m/s: {args.rpm:.3f} r/min",
                  file=sys.stderr)
        result = turning_test(args.delta_deg, args.rpm, duration_s=args.duration_s,
                              params=params, disturbance=args.disturbance,
                              sample_hz=args.sample_hz)
        return _maneuver_common(args, result, "turning")
    except (UsvModelError, OSError) as exc:
        return _fail("maneuver turning", str(exc))


def run_zigzag(args: argparse.Namespace) -> int:
    """Run ``usv-cas maneuver zigzag``."""
    from .maneuvers import zigzag_test

    try:
        result = zigzag_test(args.delta_deg, args.rpm, duration_s=args.duration_s,
                             heading_switch_deg=args.heading_deg, params=_load_params(args.params),
                             disturbance=args.disturbance, sample_hz=args.sample_hz)
        return _maneuver_common(args, result, "zigzag")
    except (UsvModelError, OSError) as exc:
        return _fail("maneuver zigzag", str(exc))


def run_identify(args: argparse.Namespace) -> int:
    """Run ``usv-cas identify``."""
    from .identification import IllConditionedWarning, ResampledTrialWarning, identify
    from .trial import read_trial
    from .validation import validate

    try:
        prior = _load_params(args.prior)
        reference = _load_params(args.compare) if args.compare else None
        trial = read_trial(args.trial, namespace=args.namespace)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", IllConditionedWarning)
            warnings.simplefilter("always", ResampledTrialWarning)
            result = identify(trial, prior=prior, refine=not args.no_refine, forgetting=args.forgetting)
        for w in caught:
            if issubclass(w.category, (IllConditionedWarning, ResampledTrialWarning)):
                print(f"usv-cas identify: warning: {w.message}", file=sys.stderr)
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        validation = validate(result.trial, result.params, simulated=result.simulated)
        if args.out:
            result.params.save(args.out)
        if args.plot:
            from . import plots

            plots.plot_identification(result, validation, args.plot)
    except (UsvModelError, OSError) as exc:
        return _fail("identify", str(exc))
    summary = result.summary()
    if args.json:
        keys = ("m11", "d11", "m22", "d22", "m33", "d33", "omega_n", "zeta", "K", "nrmse")
        _print_json({k: summary[k] for k in keys})
    else:
        method = "bias-compensated RLS" + (" + output-error refinement" if result.refined else " only")
        print(f"identified from {trial.source} ({len(result.trial)} samples, "
              f"{result.trial.duration_s:.1f} s, {method})")
        names = {"K": "gain_k"}
        for key in ("m11", "d11", "m22", "d22", "m33", "d33", "omega_n", "zeta", "K"):
            line = f"  {key:8s} {summary[key]:12.6g}"
            if result.std_percent:
                line += f" +- {result.std_percent[names.get(key, key)]:6.3f} %"
            if reference is not None:
                ref = getattr(reference, names.get(key, key))
                line += f"   reference {ref:12.6g}   error {100.0 * (summary[key] / ref - 1.0):+9.4f} %"
            print(line)
        print("  NRMSE   " + ", ".join(f"{k} {v:.4f}" for k, v in result.nrmse.items()))
        rms = result.residual_rms
        print(f"  residual RMS (noise estimate): u {rms['u']:.4g} m/s, v {rms['v']:.4g} m/s, "
              f"r {math.degrees(rms['r']):.4g} deg/s, delta {math.degrees(rms['delta']):.4g} deg, "
              f"psi {math.degrees(rms['psi']):.4g} deg")
        print("  condition numbers " + ", ".join(f"{k} {v:.3g}" for k, v in result.condition_numbers.items()))
        v = validation.summary()
        print(f"  validation: heading error rms {v['heading_rms_error_deg']:.3f} deg, "
              f"max {v['heading_max_error_deg']:.3f} deg; steering-cycle timing error max "
              f"{v['max_peak_time_error_s']:.3f} s")
    return 0


def run_validate(args: argparse.Namespace) -> int:
    """Run ``usv-cas validate-model``."""
    from .trial import read_trial
    from .validation import validate

    try:
        params = _load_params(args.params)
        trial = read_trial(args.trial, namespace=args.namespace)
        result = validate(trial, params)
        if args.plot:
            from . import plots

            plots.plot_validation(trial, result, args.plot)
    except (UsvModelError, OSError) as exc:
        return _fail("validate-model", str(exc))
    summary = result.summary()
    if args.json:
        _print_json(summary)
        return 0
    print(f"validated {trial.source} ({len(trial)} samples, {trial.duration_s:.1f} s)")
    for key, value in summary.items():
        if isinstance(value, float) and math.isfinite(value):
            print(f"  {key}: {value:.4f}")
    print("  NRMSE   " + ", ".join(f"{k} {v:.4f}" for k, v in result.nrmse.items()))
    if result.turning is not None:
        for key, value in result.turning["trial"].items():
            print(f"  {key}: trial {value:.4f}, model {result.turning['simulation'][key]:.4f}")
    return 0
