"""
Parameters of the podded-propulsion USV model (Sun et al. 2018, Sect. III, Table 2).

The defaults are the paper's identified Lanxin USV (7.02 m x 2.6 m). The paper gives no thrust
deduction t_p, propeller diameter D_p or thrust coefficient K_T, so the lumped thrust coefficient
k_T of T = k_T n^2 (eq. 7) is calibrated from its top speed: 11.0 m/s at 4000 r/min straight ahead,
where eq. (6) in steady state gives d11 u = k_T n^2.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .errors import ParameterError

#: Paper top speed used to calibrate k_T: 11.0 m/s at 4000 r/min (Table 2, Table 3).
TOP_SPEED_MPS = 11.0
TOP_THRUSTER_SPEED_RPS = 4000.0 / 60.0
D11_PAPER = 848.05


@dataclass(frozen=True)
class ModelParams:
    """
    Parameters of the 3-DOF model, eq. (6)-(8), with actuator limits; SI units.

    Attributes
    ----------
    m11, m22, m33 : float
        Inertia including added mass in surge, sway [kg] and yaw [kg m^2].
    d11, d22, d33 : float
        Linear damping in surge, sway [kg/s] and yaw [kg m^2/s].
    length_m : float
        Hull length L [m]; the pod's lever arm in eq. (7) is L/2.
    k_thrust : float
        Lumped thrust coefficient k_T = (1 - t_p) rho D_p^4 K_T of T = k_T n^2 [N s^2].
    omega_n, zeta, gain_k : float
        Steering gear eq. (8): natural frequency [rad/s], damping ratio, gain K.
    delta_max_rad : float
        Mechanical limit of the propulsion angle, |delta| <= delta_max [rad].
    delta_cmd_rate_radps : float
        Slew limit of the commanded angle delta_r seen by the gear (hardware, 5 deg/s) [rad/s].
    n_max_rps : float
        Maximum thruster speed [r/s].
    n_rate_rps2 : float
        Slew limit of the thruster speed, |dn/dt| <= n_rate [r/s^2].
    """

    m11: float = 2652.25
    d11: float = D11_PAPER
    m22: float = 2825.29
    d22: float = 10161.62
    m33: float = 4201.26
    d33: float = 22719.39
    length_m: float = 7.02
    k_thrust: float = D11_PAPER * TOP_SPEED_MPS / TOP_THRUSTER_SPEED_RPS**2
    omega_n: float = 2.84
    zeta: float = 1.53
    gain_k: float = 1.02
    delta_max_rad: float = math.radians(30.0)
    delta_cmd_rate_radps: float = math.radians(5.0)
    n_max_rps: float = 4000.0 / 60.0
    n_rate_rps2: float = 6.7

    def __post_init__(self) -> None:
        self.validate()

    @property
    def radius_m(self) -> float:
        """Own-ship safety radius, half the length (paper eq. 25) [m]."""
        return 0.5 * self.length_m

    def validate(self) -> None:
        """Raise :class:`ParameterError` naming the first field that is not finite and in range."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"model parameter {f.name!r} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"model parameter {f.name!r} must be finite, got {value!r}")
            if value <= 0.0:
                raise ParameterError(f"model parameter {f.name!r} must be > 0, got {value!r}")
        if self.delta_max_rad > math.radians(90.0):
            raise ParameterError(f"delta_max_rad must be at most pi/2, got {self.delta_max_rad!r}")
        if self.gain_k > 5.0:
            raise ParameterError(f"gain_k {self.gain_k!r} is implausible for a steering gear (> 5)")

    def replace(self, **changes: float) -> ModelParams:
        """Return a copy with ``changes`` applied (validated)."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise ParameterError(f"unknown model parameter(s): {', '.join(sorted(unknown))}")
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, float]:
        """Return the parameters as a plain ``{name: value}`` dict."""
        return {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def to_array(self) -> np.ndarray:
        """Pack into the float64 vector the compiled kernels of :mod:`usv_model.dynamics` take."""
        return np.array([getattr(self, name) for name in PARAM_ORDER], dtype=np.float64)

    @classmethod
    def from_mapping(cls, data: dict[str, Any], source: str = "<mapping>") -> ModelParams:
        """Build from a ``{name: value}`` mapping; unknown keys are errors naming ``source``."""
        if not isinstance(data, dict):
            raise ParameterError(f"{source}: model parameters must be a mapping, got {type(data).__name__}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ParameterError(f"{source}: unknown model parameter(s) {unknown}; known: {sorted(names)}")
        values = {}
        for key, value in data.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"{source}: model parameter {key!r} must be a number, got {value!r}")
            values[key] = float(value)
        try:
            return cls(**values)
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from exc

    @classmethod
    def load(cls, path: str | Path) -> ModelParams:
        """Load from a YAML file written by :meth:`save` (or any subset of fields)."""
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError) as exc:
            raise ParameterError(f"{path}: cannot read model parameters: {exc}") from exc
        if isinstance(data, dict) and "model" in data and isinstance(data["model"], dict):
            data = data["model"]
        return cls.from_mapping(data or {}, source=str(path))

    def save(self, path: str | Path) -> None:
        """Write as YAML (``model:`` mapping, SI units)."""
        Path(path).write_text(
            "# usv-cas model parameters (SI units; eq. (6)-(8) of Sun et al. 2018)\n"
            + yaml.safe_dump({"model": self.as_dict()}, sort_keys=False)
        )


#: Order of the packed parameter vector (see :meth:`ModelParams.to_array`).
PARAM_ORDER = (
    "m11", "d11", "m22", "d22", "m33", "d33", "length_m", "k_thrust",
    "omega_n", "zeta", "gain_k", "delta_max_rad", "delta_cmd_rate_radps", "n_max_rps", "n_rate_rps2",
)
