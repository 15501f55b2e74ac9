"""Input checking shared by the public functions: one sample (4,) or a batch (N, 4)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from .exceptions import PaminsaError


def as_batch(value, name: str = "pose", width: int = 4) -> tuple[np.ndarray, bool]:
    """Return ``(array of shape (N, width), was_single)``; raise ``ValueError`` on bad input.

    A single sample of shape ``(width,)`` becomes ``(1, width)``; NaN/inf and wrong shapes are
    refused with a message naming the quantity.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {value!r}") from exc
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {np.shape(value)}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is an empty batch")
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        where = f"sample {i}, component {j}" if not single else f"component {j}"
        raise ValueError(f"{name} must be finite: {where} is {arr[i, j]}")
    return np.ascontiguousarray(arr), single


def as_single(value, name: str = "pose") -> np.ndarray:
    """One sample of shape (4,), checked like :func:`as_batch`; a batch is refused."""
    arr, single = as_batch(value, name)
    if not single:
        raise ValueError(f"{name} must be one pose (x, y, θ, z) of shape (4,), got shape {arr.shape}")
    return arr[0]


_ZEROS = np.zeros(4)
_ZEROS.flags.writeable = False


def one_sample(value, *, rate: bool = False) -> np.ndarray | None:
    """``value`` as one sample of shape (4,) (floats, not copied when already so), or None
    where it is not (a batch, another shape, not numeric): the cheap check of the single-sample
    paths, whose kernel then refuses non-finite values. With ``rate``, None and 0 mean zeros
    (as in :func:`broadcast_rates`)."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value if value.shape == (4,) else None
    if rate and (value is None or (np.isscalar(value) and value == 0)):
        return _ZEROS
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr if arr.shape == (4,) else None


def like_input(result: np.ndarray, single: bool) -> np.ndarray:
    """Undo :func:`as_batch`'s leading axis for a single sample."""
    return result[0] if single else result


def broadcast_rates(rate, n: int, name: str, single: bool) -> np.ndarray:
    """Rates (pose_dot, pose_ddot): 0/None means zeros; otherwise the same shape as the pose."""
    if rate is None or (np.isscalar(rate) and rate == 0):
        return np.zeros((n, 4))
    arr, s = as_batch(rate, name)
    if s != single or arr.shape[0] != n:
        raise ValueError(f"{name} must have the shape of the pose ({'(4,)' if single else f'({n}, 4)'}), "
                         f"got {np.shape(rate)}")
    return arr


@contextmanager
def worded_for(single: bool) -> Iterator[None]:
    """Word the package's errors for the caller's input: a single sample has no sample index.

    The computational functions always name the sample of a batch (``" (sample i)"``); a public
    function given one pose wraps its work in ``with worded_for(single):`` so that the message
    of an error about sample 0 drops the index. The exception and its attributes are kept.
    """
    try:
        yield
    except PaminsaError as exc:
        if single and exc.args and isinstance(exc.args[0], str):
            exc.args = (exc.args[0].replace(" (sample 0)", ""), *exc.args[1:])
        raise
