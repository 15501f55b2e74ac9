"""paminsa-pin: Pinocchio-based rigid-body dynamics of the PAMINSA parallel manipulator.

Arakelian, Guégan, Briot, "Static and dynamic analysis of the PAMINSA", ASME IDETC 2005
(DETC2005-84679). Units everywhere: m, rad, kg, N, N·m, s.

    import paminsa_pin as pp
    robot = pp.Paminsa(pp.PaminsaParameters.paper())
    robot.static_torques([0.05, -0.03, 1.047, -0.3])
"""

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
