"""Figures in the style of the paper: Fig. 3 (torque and dexterity maps) and Figs. 6–7 (efforts along a motion).

Built on :class:`matplotlib.figure.Figure` (no pyplot): importing this module leaves the
session's matplotlib backend and figure state alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .maps import DexterityMap, TorqueMap

#: the actuators' names and the unit of each effort
ACTUATORS = ("M1", "M2", "M3", "M4")
UNITS = ("N·m", "N·m", "N·m", "N")
#: the actuated coordinates q_a and their units
COORDINATES = ("θ1", "θ2", "θ3", "Z")
COORDINATE_UNITS = ("rad", "rad", "rad", "m")


def default_vmax(tmap: TorqueMap) -> float:
    """The default colour bound of :func:`torque_map_figure`, N·m: the 90th percentile of |τ1..3|
    over the map's valid poses (1 if it has none), so that the growth near the workspace boundary
    does not wash out the interior."""
    values = np.abs(tmap.tau[..., :3].compressed())
    return float(np.percentile(values, 90)) if values.size else 1.0


def map_extrema(tmap: TorqueMap) -> np.ndarray:
    """(min, max) of τ of M1–M3 over the valid part of the map, (3, 2) N·m (NaN if none is valid)."""
    tau = tmap.tau[..., :3].reshape(-1, 3)
    if tau.count() == 0:
        return np.full((3, 2), np.nan)
    return np.column_stack([tau.min(axis=0).filled(np.nan), tau.max(axis=0).filled(np.nan)])


def _extend(lo: float, hi: float, vmax: float) -> str:
    """The colour bar's overflow arrows for data in [lo, hi] on the scale [−vmax, vmax]."""
    below, above = bool(lo < -vmax), bool(hi > vmax)
    return {(False, False): "neither", (True, False): "min", (False, True): "max"}.get((below, above), "both")


def torque_map_figure(tmap: TorqueMap, title: str = "", vmax: float | None = None, path=None, note: str = ""):
    """One panel per rotating actuator (M1–M3), one shared colour scale, workspace boundary drawn.

    Parameters
    ----------
    tmap : TorqueMap
        The map (efforts in N·m).
    title : str
        Figure title (default: the map's θ and z).
    vmax : float, optional
        Bound of the colour scale ±vmax, N·m (default: :func:`default_vmax`). Values beyond it
        are drawn in the end colours and the colour bar gets overflow arrows (its ``extend``);
        the true extrema over the valid part of the map (inside the black boundary) are printed
        under each panel.
    path : str or Path, optional
        Write a PNG there.
    note : str
        A line printed under the figure (e.g. what the scale clips, or that the values are round-off).

    Returns
    -------
    matplotlib.figure.Figure or Path
        The figure, or the written PNG's path when ``path`` is given.
    """
    tau = tmap.tau[..., :3]
    if vmax is None:
        vmax = default_vmax(tmap)
    ext = map_extrema(tmap)
    fig = Figure(figsize=(15, 5.4), layout="constrained")
    axes = fig.subplots(1, 3)
    extent = (tmap.x[0], tmap.x[-1], tmap.y[0], tmap.y[-1])
    for j, ax in enumerate(axes):
        im = ax.imshow(tau[..., j], origin="lower", extent=extent, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
        if tmap.valid.any():
            ax.contour(tmap.x, tmap.y, tmap.valid.astype(float), levels=[0.5], colors="k", linewidths=1.2)
        ax.set_title(f"{ACTUATORS[j]} (θ{j + 1}): static torque τ_st")
        lo, hi = ext[j]
        ax.set_xlabel(f"x [m]\ninside the boundary: min {lo:.4g} N·m, max {hi:.4g} N·m")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    extend = _extend(np.nanmin(ext[:, 0]), np.nanmax(ext[:, 1]), vmax) if tmap.valid.any() else "neither"
    fig.colorbar(im, ax=axes, label=f"τ_st [N·m], colour scale ±{vmax:.3g} N·m", shrink=0.9, extend=extend)
    fig.suptitle(title or f"Static input torques, θ = {np.degrees(tmap.theta):.0f}°, z = {tmap.z} m")
    if note:
        fig.supxlabel(note, fontsize=10)
    return _finish(fig, path)


def _curve(value, t):
    """A curve given as values at ``t`` or as a (times, values) pair."""
    return value if isinstance(value, tuple) else (t, value)


def efforts_figure(t, curves: dict, error=None, error_t=None, title: str = "", path=None, *,
                   arrival: float | None = None, t_end: float | None = None):
    """Efforts of M1–M4 over time, one line per model (paper Figs. 6–7); replay errors below.

    Parameters
    ----------
    t : numpy.ndarray, (N,)
        Times of the curves given as plain arrays, s.
    curves : dict
        Label → efforts (N, 4) at ``t`` (N·m ×3, N), or label → ``(times, efforts)`` for a curve
        on its own time base (another engine's output).
    error : numpy.ndarray (M, 4) or dict, optional
        A replay error q_a − q_a,ref (rad ×3, m) at ``error_t`` (s), or label → ``(times,
        error)`` for several replays; drawn as |error| on a log scale in a second row.
    arrival : float, optional
        End of the motion, s (default: ``t[-1]``): a dotted line on every panel.
    t_end : float, optional
        Right end of the common time axis, s (default: the latest time of any curve or error).
    title : str
        Figure title.
    path : str or Path, optional
        Write a PNG there.

    Returns
    -------
    matplotlib.figure.Figure or Path
        The figure, or the written PNG's path when ``path`` is given.
    """
    errors = {} if error is None else error if isinstance(error, dict) else {"replay": (error_t, error)}
    rows = 2 if errors else 1
    curves = {label: _curve(v, t) for label, v in curves.items()}
    arrival = float(t[-1]) if arrival is None else arrival
    if t_end is None:
        t_end = max(float(np.max(tc)) for tc, _ in (*curves.values(), *errors.values()))
    fig = Figure(figsize=(18, 4.4 * rows), layout="constrained")
    axes = fig.subplots(rows, 4, squeeze=False, sharex=True)
    styles = ["-", "--", ":", "-.", (0, (5, 1, 1, 1))]
    for j in range(4):
        ax = axes[0, j]
        for k, (label, (tc, tau)) in enumerate(curves.items()):
            ax.plot(tc, tau[:, j], linestyle=styles[k % len(styles)], label=label, lw=1.6)
        ax.set_title(f"{ACTUATORS[j]}: effort")
        ax.set_ylabel(f"effort [{UNITS[j]}]")
        for k, (label, (te, err)) in enumerate(errors.items()):
            axes[1, j].semilogy(te, np.maximum(np.abs(err[:, j]), 1e-16), color=f"C{3 + k}", label=label)
        if errors:
            axes[1, j].set_title(f"{ACTUATORS[j]}: |replay error|")
            c = COORDINATES[j]
            axes[1, j].set_ylabel(f"|{c} − {c},ref| [{COORDINATE_UNITS[j]}]")
        for ax in axes[:, j]:
            ax.axvline(arrival, color="0.4", ls=":", lw=1.0)
            ax.set_xlim(0.0, t_end)
            ax.grid(alpha=0.3)
        axes[-1, j].set_xlabel("t [s]")
    axes[0, 0].annotate(f"arrival {arrival:.3g} s", (arrival, 0.02), xycoords=("data", "axes fraction"),
                        ha="right", fontsize=8, color="0.3")
    axes[0, 0].legend(fontsize=8)
    if len(errors) > 1:
        axes[1, 0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _finish(fig, path)


def plot_cycle_efforts(result, path=None, *, title: str = ""):
    """Efforts and actuator speeds against their limits along a timed cycle (docs/cycle-time.md).

    Parameters
    ----------
    result : paminsa_pin.cycle.CycleResult
        From :func:`paminsa_pin.cycle.adept_cycle_time`.
    path : str or Path, optional
        Write a PNG there.
    title : str
        Figure title (default: the method, the cycle time and the payload).

    Returns
    -------
    matplotlib.figure.Figure or Path
        Two rows of four panels (M1–M4): the efforts (N·m, N) and the speeds (rad/s, m/s) over
        the cycle, the limits ±τ̄, ±ω̄ dashed, the moves' arrivals dotted.
    """
    t, tau, speed = result.timeline()
    limits = result.limits
    fig = Figure(figsize=(18, 7.5), layout="constrained")
    axes = fig.subplots(2, 4, sharex=True)
    speed_units = ("rad/s", "rad/s", "rad/s", "m/s")
    ends = np.cumsum([result.dwell, result.there.duration, result.dwell, result.back.duration])
    for j in range(4):
        for row, values, bound, unit, what in ((0, tau, limits.effort[j], UNITS[j], "effort"),
                                               (1, speed, limits.speed[j], speed_units[j], "speed")):
            ax = axes[row, j]
            ax.plot(t, values[:, j], lw=1.4, color=f"C{row}")
            for sign in (1.0, -1.0):
                ax.axhline(sign * bound, color="C3", ls="--", lw=1.0)
            for e in ends[[1, 3]]:
                ax.axvline(e, color="0.4", ls=":", lw=1.0)
            peak = float(np.abs(values[:, j]).max())
            ax.set_title(f"{ACTUATORS[j]}: {what}, peak {peak:.4g} of {bound:.4g} {unit}")
            ax.set_ylabel(f"{what} [{unit}]")
            ax.set_xlim(0.0, float(t[-1]))
            ax.grid(alpha=0.3)
        axes[1, j].set_xlabel("t [s]")
    mass = 0.0 if result.payload is None else float(result.payload.mass)
    actuator, kind = result.binding
    fig.suptitle(title or f"Adept cycle, {result.method.replace('_', '-')}: {result.duration:.4f} s "
                 f"({result.picks_per_minute:.1f} picks/min), payload {mass:g} kg; binding: {kind} of {actuator}")
    return _finish(fig, path)


def _finish(fig: Figure, path):
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
        return Path(path)
    return fig


def dexterity_map_figure(dmap, title: str = "", path=None, note: str = ""):
    """κ⁻¹ over one map or side by side over several, the workspace boundary drawn; one colour
    scale [0, v], v the maps' largest κ⁻¹ rounded up to a tenth (1 is isotropy).

    Parameters
    ----------
    dmap : DexterityMap or sequence of DexterityMap
        The map(s) (κ⁻¹ dimensionless), one panel each.
    title : str
        Figure title (default: the characteristic length).
    path : str or Path, optional
        Write a PNG there.
    note : str
        A line printed under the figure.

    Returns
    -------
    matplotlib.figure.Figure or Path
        The figure, or the written PNG's path when ``path`` is given.
    """
    dmaps: list[DexterityMap] = [dmap] if isinstance(dmap, DexterityMap) else list(dmap)
    top = max((m.extrema()[1] for m in dmaps if m.valid.any()), default=1.0)
    vmax = min(1.0, float(np.ceil(10 * top) / 10))  # the scale [0, vmax]: the maps' maximum rounded up to 0.1
    fig = Figure(figsize=(1.0 + 5.6 * len(dmaps), 5.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(dmaps)))
    images = []
    for ax, m in zip(axes, dmaps):
        extent = (m.x[0], m.x[-1], m.y[0], m.y[-1])
        images.append(ax.imshow(m.kappa, origin="lower", extent=extent, cmap="viridis", vmin=0.0, vmax=vmax))
        if m.valid.any():
            ax.contour(m.x, m.y, m.valid.astype(float), levels=[0.5], colors="k", linewidths=1.2)
        lo, hi = m.extrema()
        ax.set_title(f"θ = {np.degrees(m.theta):.0f}°, z = {m.z:g} m")
        ax.set_xlabel(f"x [m]\ninside the boundary: min {lo:.3g}, max {hi:.3g}")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    fig.colorbar(images[0], ax=list(axes), label="κ⁻¹ = σ_min/σ_max of J_L [–]", shrink=0.9)
    fig.suptitle(title or f"Dexterity κ⁻¹ of the actuation Jacobian, L = {dmaps[0].length:g} m")
    if note:
        fig.supxlabel(note, fontsize=9)
    return _finish(fig, path)


def shaking_figure(curves: dict, title: str = "", path=None, *, arrival: float | None = None):
    """The shaking wrench along a motion: |(F_x, F_y)| and F_z (N), |M_O| (N·m), one line per machine.

    Parameters
    ----------
    curves : dict
        Label → ``(t, wrench)``: times (N,) s and the shaking wrench (N, 6), (F_x, F_y, F_z) in N
        and (M_x, M_y, M_z) in N·m about the base origin (:func:`paminsa_pin.wrench.shaking_wrench`).
    title : str
        Figure title.
    path : str or Path, optional
        Write a PNG there.
    arrival : float, optional
        End of the motion, s: a dotted line on every panel.

    Returns
    -------
    matplotlib.figure.Figure or Path
        The figure, or the written PNG's path when ``path`` is given.
    """
    fig = Figure(figsize=(16, 4.6))  # a fixed layout: the constrained one costs more than the plot
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.12, top=0.86, wspace=0.22)
    axes = fig.subplots(1, 3, sharex=True)
    panels = (("horizontal shaking force |(F_x, F_y)|", "N", lambda w: np.hypot(w[:, 0], w[:, 1])),
              ("vertical shaking force F_z", "N", lambda w: w[:, 2]),
              ("shaking moment |M_O| about the base origin", "N·m", lambda w: np.linalg.norm(w[:, 3:], axis=1)))
    styles = ["-", "--", ":", "-."]
    for ax, (name, unit, value) in zip(axes, panels):
        for k, (label, (t, w)) in enumerate(curves.items()):
            v = value(np.asarray(w))
            peak = float(np.abs(v).max())
            ax.plot(t, v, linestyle=styles[k % len(styles)], lw=1.6, label=f"{label} (peak {peak:.3g} {unit})")
        if arrival is not None:
            ax.axvline(arrival, color="0.4", ls=":", lw=1.0)
        ax.set_title(name)
        ax.set_ylabel(f"[{unit}]")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _finish(fig, path)
