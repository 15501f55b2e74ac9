"""Figures in the style of the paper: Fig. 3 (torque maps) and Figs. 6–7 (efforts along a motion)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .maps import TorqueMap  # noqa: E402

UNITS = ("N·m", "N·m", "N·m", "N")


def default_vmax(tmap: TorqueMap) -> float:
    """The default colour bound of :func:`torque_map_figure`, N·m: the 90th percentile of |τ1..3|
    over the map's valid poses (1 if it has none), so that the growth near the workspace boundary
    does not wash out the interior."""
    values = np.abs(tmap.tau[..., :3].compressed())
    return float(np.percentile(values, 90)) if values.size else 1.0


def torque_map_figure(tmap: TorqueMap, title: str = "", vmax: float | None = None, path=None):
    """One panel per rotating actuator (M1–M3), one shared colour scale, workspace boundary drawn.

    ``vmax`` (N·m) bounds the colour scale (default: :func:`default_vmax`).
    """
    tau = tmap.tau[..., :3]
    if vmax is None:
        vmax = default_vmax(tmap)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), constrained_layout=True)
    extent = (tmap.x[0], tmap.x[-1], tmap.y[0], tmap.y[-1])
    for j, ax in enumerate(axes):
        im = ax.imshow(tau[..., j], origin="lower", extent=extent, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
        ax.contour(tmap.x, tmap.y, tmap.valid.astype(float), levels=[0.5], colors="k", linewidths=1.2)
        ax.set_title(f"input torque of actuator {j + 1}")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    fig.colorbar(im, ax=axes, label="static torque [N·m]", shrink=0.9)
    fig.suptitle(title or f"Static input torques, θ = {np.degrees(tmap.theta):.0f}°, z = {tmap.z} m")
    return _finish(fig, path)


def efforts_figure(t, curves: dict[str, np.ndarray], error=None, error_t=None, title: str = "", path=None):
    """Efforts of the four actuators over time, one line per model (paper Figs. 6–7).

    ``curves`` maps a label to efforts (N, 4); ``error`` (M, 4) is a tracking error (rad, m)
    drawn in a lower panel (log scale) at times ``error_t`` (s).
    """
    rows = 2 if error is not None else 1
    fig, axes = plt.subplots(rows, 4, figsize=(18, 4.2 * rows), squeeze=False, constrained_layout=True)
    styles = ["-", "--", ":", "-."]
    for j in range(4):
        ax = axes[0, j]
        for (label, tau), ls in zip(curves.items(), styles):
            ax.plot(t, tau[:, j], ls, label=label, lw=1.6)
        ax.set_title(f"actuator {j + 1}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"effort [{UNITS[j]}]")
        ax.grid(alpha=0.3)
        if error is not None:
            ax = axes[1, j]
            ax.semilogy(error_t, np.maximum(np.abs(error[:, j]), 1e-16), color="tab:red")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"|replay error| [{'m' if j == 3 else 'rad'}]")
            ax.grid(alpha=0.3)
    axes[0, 0].legend()
    if title:
        fig.suptitle(title)
    return _finish(fig, path)


def _finish(fig, path):
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return Path(path)
    return fig
