"""The paper's Figs. 6–7: actuator efforts along a 1 m/s² trajectory, Pinocchio vs the paper's
Lagrange model (corrected and as printed), and the forward replay's tracking error.

    python examples/figs_6_7.py [OUT_DIR]         # default: examples/figures
"""

import argparse
from pathlib import Path

import numpy as np

import paminsa_pin as pp
from paminsa_pin.paper import PaperModel
from paminsa_pin.plots import efforts_figure

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("out", nargs="?", type=Path, default=Path(__file__).parent / "figures",
                    help="folder for the figures (default: examples/figures)")
out = parser.parse_args().out
robot = pp.Paminsa()
traj = pp.trajectory.paper_like(robot.params)
q0, v0, _ = robot.state(traj.pose[0])
sim = pp.simulate(robot, pp.simulation.trajectory_efforts(robot, traj, 2.0, 1e-3), (q0, v0), 2.0, 1e-3)
args = traj.at(sim.t)  # the motion (1.78 s), then the final pose held at rest until 2 s
curves = {
    "Pinocchio (RNEA, closed loop)": robot.inverse_dynamics(*args),
    "paper, corrected": PaperModel(robot.params).inverse_dynamics(*args),
    "paper, as printed": PaperModel(robot.params, corrected=False).inverse_dynamics(*args),
}
error = sim.q_a - robot.inverse_geometry(args[0])
path = efforts_figure(sim.t, curves, error=error, error_t=sim.t, arrival=traj.duration,
                      path=out / "fig6_7_dynamics.png",
                      title="Efforts of M1–M4 along the paper-like trajectory; open-loop replay error below")
ref = curves["Pinocchio (RNEA, closed loop)"]
for name, tau in curves.items():
    rel = np.max(np.abs(tau - ref).max(0) / np.abs(ref).max(0))
    print(f"{name:32s} peak |τ| = {np.abs(tau).max(0).round(4)}  vs Pinocchio: {100 * rel:.3g} % of the peak")
print(f"replay: max |q_a error| = {np.abs(error).max():.2e}, closure residual ≤ {sim.closure_residual.max():.1e} m")
print(path)
