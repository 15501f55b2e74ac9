"""Workspace maps (the paper's Fig. 3): the static efforts and the dexterity over the workspace."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.ndimage
from tqdm.auto import tqdm

from .dexterity import inverse_condition, resolve_length
from .geometry import actuation_jacobian, regular_mask
from .parameters import PaminsaParameters
from .robot import Paminsa


@dataclass(frozen=True)
class TorqueMap:
    """Static efforts over a horizontal grid of platform positions at fixed θ and z.

    Attributes
    ----------
    x, y : numpy.ndarray, (nx,) and (ny,)
        Grid coordinates of the platform centre, m.
    theta, z : float
        Platform orientation (rad) and height (m) of the map.
    tau : numpy.ma.MaskedArray, (ny, nx, 4)
        Efforts (M1, M2, M3 in N·m, M4 in N), masked outside the workspace or near singularities.
    valid : numpy.ndarray of bool, (ny, nx)
        True where the pose is assemblable, regular and connected to the map's centre.
    """

    x: np.ndarray
    y: np.ndarray
    theta: float
    z: float
    tau: np.ma.MaskedArray
    valid: np.ndarray

    def max_abs(self, actuator: int) -> float:
        """Largest |τ| of one actuator (0-based) over the valid part of the map."""
        return float(np.abs(self.tau[..., actuator]).max())


def _connected_to_centre(valid: np.ndarray, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Keep the regular poses connected (on the grid) to the one nearest the map's centre.

    Beyond the singularity curve that surrounds it lie poses of other working modes (a P5 past
    its actuator axis): not reachable without crossing a singularity, so not the workspace.
    """
    grid = valid.reshape(X.shape)
    labels, _ = scipy.ndimage.label(grid)
    centre = np.unravel_index(_centre(X, Y, valid), X.shape)
    return (labels == labels[centre]).ravel() if grid[centre] else np.zeros(valid.shape, bool)


def _centre(X: np.ndarray, Y: np.ndarray, valid: np.ndarray) -> int:
    """Flat index of the valid grid point nearest the map's centre."""
    r2 = (X - X.mean()) ** 2 + (Y - Y.mean()) ** 2
    return int(np.argmin(np.where(valid, r2.ravel(), np.inf)))


def _grid(robot: Paminsa, theta: float, z: float, x_range: tuple[float, float], y_range: tuple[float, float],
          resolution: int | tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The map's grid (x (nx,), y (ny,) in m), its poses (nx·ny, 4) at (θ, z), and the flat mask
    of the poses that are assemblable, regular and connected to the centre (the nominal
    working mode only: beyond the type-II singularity curve around the centre the sign of
    det ∂(θ1,θ2,θ3)/∂(x,y,θ) flips, geometry.working_mode_mask)."""
    nx, ny = (resolution, resolution) if isinstance(resolution, (int, np.integer)) else resolution
    if nx < 2 or ny < 2 or not (x_range[1] > x_range[0] and y_range[1] > y_range[0]):
        raise ValueError(f"need ≥ 2 points and increasing ranges, got {resolution}, {x_range}, {y_range}")
    if not np.all(np.isfinite([theta, z, *x_range, *y_range])):
        raise ValueError("theta, z and the ranges must be finite")
    x = np.linspace(*x_range, int(nx))
    y = np.linspace(*y_range, int(ny))
    X, Y = np.meshgrid(x, y)
    poses = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, theta), np.full(X.size, z)])
    with np.errstate(divide="ignore", invalid="ignore"):  # inf/NaN where a P5 is on its axis
        Ja = actuation_jacobian(robot.params, poses)
    return x, y, poses, _connected_to_centre(regular_mask(robot.params, poses, robot.max_condition, Ja), X, Y)


def static_torque_map(
    theta: float = np.pi / 3,
    z: float = -0.3,
    x_range: tuple[float, float] = (-0.32, 0.32),
    y_range: tuple[float, float] = (-0.32, 0.32),
    resolution: int | tuple[int, int] = 200,
    params: PaminsaParameters | None = None,
    *,
    robot: Paminsa | None = None,
    progress: bool = True,
    chunk: int = 2000,
) -> TorqueMap:
    """Static efforts over the workspace at fixed (θ, z), Pinocchio path.

    Parameters
    ----------
    theta : float
        Platform orientation, rad (the paper's Fig. 3 uses π/3).
    z : float
        Platform height, m.
    x_range, y_range : (float, float)
        Extent of the grid, m.
    resolution : int or (int, int)
        Grid points along x and y.
    params : PaminsaParameters, optional
        Machine parameters (default: the paper's set); ignored when ``robot`` is given.
    progress : bool
        Show a tqdm progress bar.
    """
    robot = robot or Paminsa(params)
    x, y, poses, valid = _grid(robot, theta, z, x_range, y_range, resolution)
    nx, ny = x.size, y.size
    tau = np.zeros((poses.shape[0], 4))
    idx = np.flatnonzero(valid)
    chunks = [idx[i : i + chunk] for i in range(0, idx.size, chunk)]
    for part in tqdm(chunks, desc="torque map", unit="chunk", disable=not progress or len(chunks) < 3):
        tau[part] = robot.static_torques(poses[part])
    mask = np.repeat(~valid[:, None], 4, axis=1)
    tau_grid = np.ma.MaskedArray(tau, mask=mask).reshape(int(ny), int(nx), 4)
    return TorqueMap(x, y, float(theta), float(z), tau_grid, valid.reshape(int(ny), int(nx)))


@dataclass(frozen=True)
class DexterityMap:
    """The inverse condition number κ⁻¹ of the dimensionless actuation Jacobian over a
    horizontal grid of platform positions at fixed θ and z (:mod:`paminsa_pin.dexterity`).

    Attributes
    ----------
    x, y : numpy.ndarray, (nx,) and (ny,)
        Grid coordinates of the platform centre, m.
    theta, z : float
        Platform orientation (rad) and height (m) of the map.
    kappa : numpy.ma.MaskedArray, (ny, nx)
        κ⁻¹ in [0, 1] (dimensionless), masked where ``valid`` is False.
    valid : numpy.ndarray of bool, (ny, nx)
        True where the pose is assemblable, regular and connected to the map's centre, as in
        :class:`TorqueMap`.
    length : float
        The characteristic length L of the scaling, m.
    """

    x: np.ndarray
    y: np.ndarray
    theta: float
    z: float
    kappa: np.ma.MaskedArray
    valid: np.ndarray
    length: float

    def extrema(self) -> tuple[float, float]:
        """(min, max) of κ⁻¹ over the valid part of the map (NaN if none is valid)."""
        if self.kappa.count() == 0:
            return float("nan"), float("nan")
        return float(self.kappa.min()), float(self.kappa.max())


def dexterity_map(
    theta: float = np.pi / 3,
    z: float = -0.3,
    x_range: tuple[float, float] = (-0.32, 0.32),
    y_range: tuple[float, float] = (-0.32, 0.32),
    resolution: int | tuple[int, int] = 200,
    params: PaminsaParameters | None = None,
    *,
    robot: Paminsa | None = None,
    length: float | None = None,
) -> DexterityMap:
    """κ⁻¹ over the workspace at fixed (θ, z), on the grid and workspace mask of
    :func:`static_torque_map` (the paper's Fig. 3 layout).

    Parameters
    ----------
    theta : float
        Platform orientation, rad.
    z : float
        Platform height, m.
    x_range, y_range : (float, float)
        Extent of the grid, m.
    resolution : int or (int, int)
        Grid points along x and y.
    params : PaminsaParameters, optional
        Machine parameters (default: the paper's set); ignored when ``robot`` is given.
    length : float, optional
        Characteristic length L, m (default: the platform radius,
        :func:`~paminsa_pin.dexterity.characteristic_length`).
    """
    robot = robot or Paminsa(params)
    L = resolve_length(robot.params, length)
    x, y, poses, valid = _grid(robot, theta, z, x_range, y_range, resolution)
    nx, ny = x.size, y.size
    kappa = np.zeros(poses.shape[0])
    if valid.any():
        kappa[valid] = inverse_condition(robot, poses[valid], length=L)
    grid = np.ma.MaskedArray(kappa, mask=~valid).reshape(int(ny), int(nx))
    return DexterityMap(x, y, float(theta), float(z), grid, valid.reshape(int(ny), int(nx)), float(L))
