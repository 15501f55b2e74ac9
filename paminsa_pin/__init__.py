"""paminsa-pin: Pinocchio-based rigid-body dynamics of the PAMINSA parallel manipulator.

Arakelian, Guégan, Briot, "Static and dynamic analysis of the PAMINSA", ASME IDETC 2005
(DETC2005-84679). Units everywhere: m, rad, kg, N, N·m, s.

    import paminsa_pin as pp
    robot = pp.Paminsa(pp.PaminsaParameters.paper())
    robot.static_torques([0.05, -0.03, 1.047, -0.3])

The names below, and the package's modules (``pp.geometry``, ``pp.simulation``, ...), are
imported on first use (PEP 562): ``import paminsa_pin`` costs next to nothing, and a command
pays only for what it uses (``paminsa --version`` does not load Pinocchio, numba or scipy).
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # typing.TYPE_CHECKING, without importing typing (2–3 ms of every command's start-up)

if TYPE_CHECKING:  # what the names are, for type checkers and IDEs (imported on first use below)
    from . import cycle, dexterity, paper, trajectory, wrench
    from ._version import __version__
    from .balancing import balance
    from .exceptions import (
        ConvergenceError,
        InfeasibleTaskError,
        PaminsaError,
        ParameterError,
        SingularityError,
        WorkingModeError,
        WorkspaceError,
    )
    from .geometry import NOMINAL_POSE
    from .limits import ActuatorLimits
    from .maps import DexterityMap, TorqueMap, dexterity_map, static_torque_map
    from .parameters import Counterweight, PaminsaParameters
    from .robot import Paminsa, load
    from .simulation import SimulationResult, simulate
    from .statics import Payload

#: public name → the module (relative to the package) that defines it; a module's own name maps to ""
_EXPORTS = {
    "NOMINAL_POSE": "geometry",
    "ActuatorLimits": "limits",
    "ConvergenceError": "exceptions",
    "Counterweight": "parameters",
    "DexterityMap": "maps",
    "InfeasibleTaskError": "exceptions",
    "Paminsa": "robot",
    "PaminsaError": "exceptions",
    "PaminsaParameters": "parameters",
    "ParameterError": "exceptions",
    "Payload": "statics",
    "SimulationResult": "simulation",
    "SingularityError": "exceptions",
    "TorqueMap": "maps",
    "WorkingModeError": "exceptions",
    "WorkspaceError": "exceptions",
    "__version__": "_version",
    "balance": "balancing",
    "cycle": "",
    "dexterity": "",
    "dexterity_map": "maps",
    "load": "robot",
    "paper": "",
    "simulate": "simulation",
    "static_torque_map": "maps",
    "trajectory": "",
    "wrench": "",
}

__all__ = [
    "NOMINAL_POSE",
    "ActuatorLimits",
    "ConvergenceError",
    "Counterweight",
    "DexterityMap",
    "InfeasibleTaskError",
    "Paminsa",
    "PaminsaError",
    "PaminsaParameters",
    "ParameterError",
    "Payload",
    "SimulationResult",
    "SingularityError",
    "TorqueMap",
    "WorkingModeError",
    "WorkspaceError",
    "__version__",
    "balance",
    "cycle",
    "dexterity",
    "dexterity_map",
    "load",
    "paper",
    "simulate",
    "static_torque_map",
    "trajectory",
    "wrench",
]


def __getattr__(name: str):
    """A public name, or one of the package's modules (``pp.geometry``), imported on first use."""
    module = _EXPORTS.get(name)
    if module:
        value = getattr(importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value  # later lookups are plain attribute reads
        return value
    if not name.startswith("__"):
        try:
            return importlib.import_module(f".{name}", __name__)  # also sets it as an attribute
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":  # the module exists but fails to import
                raise
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
