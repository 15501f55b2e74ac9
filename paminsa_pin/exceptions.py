"""The package's own exceptions.

Every user error is one of these (or a plain ``ValueError`` for malformed input), raised
before anything is changed, with a message that says which leg, which quantity and by how much.
"""

from __future__ import annotations


class PaminsaError(Exception):
    """Base class of every error raised by paminsa-pin on purpose."""


class ParameterError(PaminsaError, ValueError):
    """Invalid machine parameters (non-positive length or mass, k <= 1, unknown TOML key, ...)."""


class WorkspaceError(PaminsaError, ValueError):
    """A pose (or a trajectory sample) where the machine cannot be assembled.

    Attributes
    ----------
    leg : int or None
        The leg (1, 2 or 3) that cannot assemble, when one leg is to blame.
    index : int or None
        Index of the first offending sample in a batch.
    """

    def __init__(self, message: str, *, leg: int | None = None, index: int | None = None):
        super().__init__(message)
        self.leg = leg
        self.index = index


class SingularityError(PaminsaError, ValueError):
    """A configuration at or too near a singularity (condition number in the message).

    Attributes
    ----------
    condition : float
        The condition number that exceeded its bound.
    index : int or None
        Index of the first offending sample in a batch.
    """

    def __init__(self, message: str, *, condition: float = float("inf"), index: int | None = None):
        super().__init__(message)
        self.condition = condition
        self.index = index


class WorkingModeError(SingularityError):
    """A pose in another working mode than the nominal one (beyond a type-II singularity).

    The nominal working mode is the sign of det ∂(θ1, θ2, θ3)/∂(x, y, θ) at the home pose H0;
    a pose where the sign differs cannot be reached from H0 without crossing a parallel
    singularity. Pass ``working_mode="any"`` to the function to accept it.

    Attributes
    ----------
    sign : int
        The sign (+1 or −1) of the determinant at the offending pose.
    pose : tuple of 4 floats or None
        The offending pose (x, y, θ, z), m and rad.
    """

    def __init__(self, message: str, *, sign: int = 0, pose: tuple[float, ...] | None = None,
                 index: int | None = None):
        super().__init__(message, condition=float("inf"), index=index)
        self.sign = sign
        self.pose = pose


class ConvergenceError(PaminsaError, RuntimeError):
    """An iterative solver (forward geometry) did not converge."""


class InfeasibleTaskError(PaminsaError, ValueError):
    """A task the actuators cannot do within their limits, or a timing solver that found no
    solution (the message says which actuator, which quantity and by how much).

    Attributes
    ----------
    actuator : str or None
        ``"M1"`` … ``"M4"``, when one actuator is to blame.
    quantity : str or None
        ``"effort"`` or ``"speed"``.
    margin : float or None
        Limit minus need (negative: short by that much), N·m or N (rad/s or m/s).
    """

    def __init__(self, message: str, *, actuator: str | None = None, quantity: str | None = None,
                 margin: float | None = None):
        super().__init__(message)
        self.actuator = actuator
        self.quantity = quantity
        self.margin = margin
