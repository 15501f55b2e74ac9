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


class ConvergenceError(PaminsaError, RuntimeError):
    """An iterative solver (forward geometry) did not converge."""
