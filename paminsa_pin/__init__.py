"""paminsa-pin: Pinocchio-based rigid-body dynamics of the PAMINSA parallel manipulator.

Arakelian, Guégan, Briot, "Static and dynamic analysis of the PAMINSA", ASME IDETC 2005
(DETC2005-84679). Units everywhere: m, rad, kg, N, N·m, s.

    import paminsa_pin as pp
    robot = pp.Paminsa(pp.PaminsaParameters.paper())
    robot.static_torques([0.05, -0.03, 1.047, -0.3])
"""

from . import paper, trajectory
from .balancing import balance
from .exceptions import (
    ConvergenceError,
    PaminsaError,
    ParameterError,
    SingularityError,
    WorkingModeError,
    WorkspaceError,
)
from .maps import TorqueMap, static_torque_map
from .geometry import NOMINAL_POSE
from .robot import Paminsa, load
from .parameters import Counterweight, PaminsaParameters
from .simulation import SimulationResult, simulate
from .statics import Payload

__version__ = "0.1.0"

__all__ = [
    "NOMINAL_POSE",
    "ConvergenceError",
    "Counterweight",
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
    "balance",
    "load",
    "paper",
    "simulate",
    "static_torque_map",
    "trajectory",
]
