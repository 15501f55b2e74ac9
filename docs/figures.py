"""Draw the figures of the documentation from the package's own geometry.

    python docs/figures.py [--out docs/figures]

writes ``top_view.png`` (the machine seen from above at the reference pose S, with the leg
planes and the type-II circle) and ``leg_plane.png`` (leg 1's pantograph in its plane at S,
every joint labelled). Both are drawn from :mod:`paminsa_pin.geometry` for the paper's
parameters, so they show exactly what the code computes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from paminsa_pin import geometry
from paminsa_pin.parameters import PaminsaParameters

S = np.array([0.05, -0.03, np.pi / 3, -0.3])  # the reference pose (x, y, θ, z), m and rad


def top_view(params: PaminsaParameters, pose: np.ndarray, path: Path) -> None:
    """The base, the actuator axes, the leg planes and the platform seen from above (m)."""
    g = geometry.leg_geometry(params, pose[None])
    e = geometry.axis_points(params)
    p5 = geometry.platform_points(params, pose[None])[0]
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(params.R_b * np.cos(t), params.R_b * np.sin(t), color="0.8", lw=1, label="base circle, radius R_b")
    r_II = np.sqrt(params.R_b**2 + params.R_pl**2 - 2 * params.R_b * params.R_pl * np.cos(pose[2]))
    ax.plot(r_II * np.cos(t), r_II * np.sin(t), "k--", lw=1, label=f"type-II circle at θ = 60°, r = {r_II:.3f} m")
    for k in range(3):
        u = np.array([np.cos(g.beta[0, k]), np.sin(g.beta[0, k])])
        slider, out = e[k] + g.X4[0, k] * u, e[k] + g.X1[0, k] * u
        ax.plot(*np.array([slider, out]).T, color="tab:blue", lw=1.5,
                label="leg planes (8 → axis → 5)" if k == 0 else None)
        ax.plot(*np.array([e[k], e[k] - params.l_B10 * u]).T, color="0.4", lw=4, alpha=0.5,
                label="B10 (outboard)" if k == 0 else None)
        ax.plot(*e[k], "ko", ms=6)
        ax.plot(*slider, "s", color="tab:orange", ms=6, label="slider P8" if k == 0 else None)
        ax.annotate(f"M{k + 1}: e_{k + 1}", e[k], textcoords="offset points", xytext=(6, -12))
        ax.annotate(f"P5_{k + 1}", out, textcoords="offset points", xytext=(4, 4), color="tab:red")
        ax.annotate("", out, xytext=e[k] + 0.6 * g.X1[0, k] * u,
                    arrowprops={"arrowstyle": "->", "color": "tab:blue"})
    tri = np.vstack([p5[:, :2], p5[:1, :2]])
    ax.fill(*tri.T, color="tab:red", alpha=0.25, label="platform (P6 = P5 seen from above)")
    ax.plot(*pose[:2], "r+", ms=10)
    ax.annotate("(x, y)", pose[:2], textcoords="offset points", xytext=(5, -12), color="tab:red")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Top view at S = (0.05 m, −0.03 m, 60°, −0.3 m)")
    ax.legend(loc="lower center", fontsize=7, ncol=2, bbox_to_anchor=(0.5, -0.32))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def leg_plane(params: PaminsaParameters, pose: np.ndarray, path: Path, leg: int = 0) -> None:
    """One pantograph in its plane (r along u_k from the axis, h the world height, m)."""
    g = geometry.leg_geometry(params, pose[None])
    k = params.k
    P = {
        "8": np.array([g.X4[0, leg], 0.0]),
        "9": np.array([g.r9[0, leg], g.h9[0, leg]]),
        "5": np.array([g.X1[0, leg], g.z5[0, leg]]),
        "3": np.array([0.0, g.z5[0, leg] / k]),
        "2": np.array([0.0, g.Z[0]]),
    }
    P["4"] = (P["5"] + (k - 1) * P["9"]) / k
    P["7"] = P["8"] + (P["5"] - P["9"]) / k
    P["6"] = P["5"] - np.array([0.0, params.l_B5])
    bars = {"B8": ("8", "9", "tab:blue"), "B4": ("9", "5", "tab:green"), "B7": ("8", "7", "tab:blue"),
            "B3": ("7", "4", "tab:green"), "B2": ("2", "3", "0.5"), "B5": ("5", "6", "0.2")}
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    ax.axhline(0, color="tab:orange", lw=1, ls=":", label="guide of joint 8 (h = 0)")
    ax.axvline(0, color="0.6", lw=1, ls="-.", label="actuator axis (r = 0)")
    ax.plot([0, -params.l_B10], [0, 0], color="0.4", lw=5, alpha=0.5, label="B10")
    for name, (a, b, colour) in bars.items():
        ax.plot(*np.array([P[a], P[b]]).T, color=colour, lw=3)
        mid = (P[a] + P[b]) / 2
        ax.annotate(name, mid, textcoords="offset points", xytext=(5, 3), fontsize=9, color=colour)
    ax.plot(*np.array([P["8"], P["5"]]).T, "k:", lw=1, label="8, 3, 5 collinear: P5 = k·P3 − (k−1)·P8")
    for name, p in P.items():
        ax.plot(*p, "ko", ms=5)
        ax.annotate(name, p, textcoords="offset points", xytext=(-12, 4), fontsize=11, weight="bold")
    ax.plot(*P["2"], "s", color="0.4", ms=9, label="carriage of M4, height Z")
    ax.set_aspect("equal")
    ax.set_xlabel("r [m] (along u_1 from the actuator axis)")
    ax.set_ylabel("h [m] (world height)")
    ax.set_title(f"Leg {leg + 1} in its plane at S: X1 = {g.X1[0, leg]:.3f} m, X4 = {g.X4[0, leg]:.3f} m")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "figures")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    plt.switch_backend("Agg")  # files only, no window
    params = PaminsaParameters.paper()
    top_view(params, S, args.out / "top_view.png")
    leg_plane(params, S, args.out / "leg_plane.png")


if __name__ == "__main__":
    main()
