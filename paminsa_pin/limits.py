"""Actuator limits: the efforts and speeds the four motors can give (docs/cycle-time.md).

The bounds are symmetric: |τ_k| ≤ effort_k and |q̇_a,k| ≤ speed_k for the actuators M1–M3
(revolute: N·m, rad/s) and M4 (the vertical carriage: N, m/s). The paper names no motors;
:meth:`ActuatorLimits.default` is an assumption, documented with its reasoning in
docs/cycle-time.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import ParameterError
from .parameters import read_toml

__all__ = ["ACTUATORS", "ActuatorLimits"]

#: the actuators in the order of q_a = (θ1, θ2, θ3, Z)
ACTUATORS = ("M1", "M2", "M3", "M4")
_EFFORT_UNITS = ("N·m", "N·m", "N·m", "N")
_SPEED_UNITS = ("rad/s", "rad/s", "rad/s", "m/s")

# The default (docs/cycle-time.md#the-default-limits): every actuator may give 3 times the largest
# holding effort the paper's set needs over the regular test region (28.3 N·m for M1-M3, 211 N for
# M4, rounded up to the catalogue-like values below), at the output speed of a 3000 rpm servo
# through the gearbox that gives that torque, and for M4 a ball screw's typical 2 m/s.
_DEFAULT_EFFORT = (75.0, 75.0, 75.0, 900.0)
_DEFAULT_SPEED = (10.0, 10.0, 10.0, 2.0)


def _vector(name: str, values: Any, units: tuple[str, ...]) -> tuple[float, float, float, float]:
    """Four positive finite numbers, or a :class:`ParameterError` naming the actuator."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) != 4:
        raise ParameterError(
            f"actuator {name} limits must be 4 numbers (M1, M2, M3 in {units[0]}, M4 in {units[3]}), "
            f"got {values!r}"
        )
    out = []
    for actuator, value, unit in zip(ACTUATORS, values, units):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ParameterError(f"{name} limit of {actuator} must be a number ({unit}), got {value!r}")
        v = float(value)
        if not math.isfinite(v) or v <= 0.0:
            raise ParameterError(f"{name} limit of {actuator} must be finite and > 0 {unit}, got {value!r}")
        out.append(v)
    return out[0], out[1], out[2], out[3]


@dataclass(frozen=True)
class ActuatorLimits:
    """Symmetric bounds on the four actuators' efforts and speeds.

    Parameters
    ----------
    effort : 4 numbers
        |τ_k| ≤ effort_k: M1, M2, M3 in N·m, M4 in N (> 0, finite).
    speed : 4 numbers
        |q̇_a,k| ≤ speed_k: θ̇1, θ̇2, θ̇3 in rad/s, Ż in m/s (> 0, finite).

    Raises
    ------
    ParameterError
        A bound that is not a positive finite number; the message names the actuator and the
        quantity.
    """

    effort: tuple[float, float, float, float]
    speed: tuple[float, float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "effort", _vector("effort", self.effort, _EFFORT_UNITS))
        object.__setattr__(self, "speed", _vector("speed", self.speed, _SPEED_UNITS))

    @classmethod
    def default(cls) -> ActuatorLimits:
        """The assumed motors of docs/cycle-time.md: 90 N·m and 10 rad/s for M1–M3, 650 N and
        2 m/s for M4 (three times the paper set's largest holding efforts over the regular
        test region, at the output speed of a 3000 rpm servo through a matching gearbox)."""
        return cls(_DEFAULT_EFFORT, _DEFAULT_SPEED)

    @property
    def effort_array(self) -> np.ndarray:
        """The effort bounds as an array (4,) (N·m, N·m, N·m, N)."""
        return np.array(self.effort)

    @property
    def speed_array(self) -> np.ndarray:
        """The speed bounds as an array (4,) (rad/s, rad/s, rad/s, m/s)."""
        return np.array(self.speed)

    def to_dict(self) -> dict[str, list[float]]:
        """``{"effort": [...], "speed": [...]}``: the ``[limits]`` table of a parameter file."""
        return {"effort": list(self.effort), "speed": list(self.speed)}

    @classmethod
    def from_dict(cls, table: Any) -> ActuatorLimits:
        """Inverse of :meth:`to_dict`; both keys are required, others are errors."""
        if not isinstance(table, dict):
            raise ParameterError("the [limits] table must be a table with keys effort and speed")
        unknown = set(table) - {"effort", "speed"}
        missing = {"effort", "speed"} - set(table)
        if unknown or missing:
            raise ParameterError(
                "[limits] needs exactly the keys effort = [M1, M2, M3, M4] (N·m, N) and speed = "
                "[M1, M2, M3, M4] (rad/s, m/s)"
                + (f"; unknown: {sorted(unknown)}" if unknown else "")
                + (f"; missing: {sorted(missing)}" if missing else "")
            )
        return cls(table["effort"], table["speed"])

    @classmethod
    def from_toml(cls, path: str | Path, *, default: ActuatorLimits | None = None) -> ActuatorLimits:
        """The ``[limits]`` table of a parameter file (the same file as
        :meth:`PaminsaParameters.from_toml <paminsa_pin.PaminsaParameters.from_toml>` reads)::

            [limits]
            effort = [90.0, 90.0, 90.0, 650.0]   # M1, M2, M3 in N·m, M4 in N
            speed = [10.0, 10.0, 10.0, 2.0]      # rad/s, m/s

        Parameters
        ----------
        path : str or Path
            The TOML file.
        default : ActuatorLimits, optional
            Returned when the file has no ``[limits]`` table (otherwise that is an error).
        """
        data = read_toml(path, "parameter file")
        if "limits" not in data:
            if default is not None:
                return default
            raise ParameterError(f"{path}: no [limits] table (effort = [...], speed = [...])")
        try:
            return cls.from_dict(data["limits"])
        except ParameterError as exc:
            raise ParameterError(f"{path}: {exc}") from exc

    def to_toml_string(self) -> str:
        """The ``[limits]`` table as TOML text (append it to a parameter file)."""
        return (f"[limits]\neffort = {list(self.effort)!r}  # M1, M2, M3 in N·m, M4 in N\n"
                f"speed = {list(self.speed)!r}  # rad/s, m/s\n")
