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
args = (traj.pose, traj.pose_dot, traj.pose_ddot)
curves = {
    "Pinocchio (RNEA, closed loop)": robot.inverse_dynamics(*args),
    "paper, corrected": PaperModel(robot.params).inverse_dynamics(*args),
    "paper, as printed": PaperModel(robot.params, corrected=False).inverse_dynamics(*args),
}
q0, v0, _ = robot.state(traj.pose[0])
sim = pp.simulate(robot, pp.simulation.trajectory_efforts(robot, traj, 2.0, 1e-3), (q0, v0), 2.0, 1e-3)
error = sim.q_a - robot.inverse_geometry(traj.at(sim.t)[0])
path = efforts_figure(traj.t, curves, error=error, error_t=sim.t, path=out / "fig6_7_dynamics.png",
                      title="Efforts along the paper-like trajectory; replay error below")
ref = curves["Pinocchio (RNEA, closed loop)"]
for name, tau in curves.items():
    rel = np.max(np.abs(tau - ref).max(0) / np.abs(ref).max(0))
    print(f"{name:32s} peak |τ| = {np.abs(tau).max(0).round(4)}  vs Pinocchio: {rel:.2e}")
print(f"replay: max |q_a error| = {np.abs(error).max():.2e}, closure residual ≤ {sim.closure_residual.max():.1e} m")
print(path)
