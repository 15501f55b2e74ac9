"""Validate the closed-loop dynamics of the PAMINSA against MuJoCo (the paper used ADAMS).

Runs, on the paper's parameters and the paper-like trajectory:

1. MuJoCo's inverse dynamics of the open tree, projected on the actuators with MuJoCo's own
   constraint Jacobian, against ours;
2. a MuJoCo forward replay (RK4, stiff equalities) driven by our efforts, open loop and with a
   PD loop on q_a;
3. the exported MJCF read back by Pinocchio's MJCF parser: mass matrix and efforts.

Writes the MJCF and a paper-style figure (Figs. 6–7 of the paper) and prints the agreement.

    python examples/mujoco_validation.py [--out DIR] [--samples 400] [--timestep 1e-4]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from paminsa_pin.export import build_mjcf
from paminsa_pin.robot import Paminsa
from paminsa_pin.trajectory import paper_like
from paminsa_pin.validate import comparison_figure, run_validation


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/mujoco"), help="output directory")
    ap.add_argument("--samples", type=int, default=400, help="trajectory samples for the inverse dynamics")
    ap.add_argument("--timestep", type=float, default=1e-4, help="MuJoCo step, s")
    ap.add_argument("--duration", type=float, default=2.0, help="replay duration, s")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    robot = Paminsa()
    traj = paper_like(robot.params)
    export = build_mjcf(robot=robot, timestep=args.timestep)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "paminsa.xml").write_text(export.xml)
    print(f"MJCF: {args.out / 'paminsa.xml'}")
    print(f"  merged massless bodies: {export.merged}")
    print("  inertia gauges (null space of M): "
          + ", ".join(f"{b}: {g:g} kg·m²" + ("" if d is None else f" (from {d})")
                      for b, (d, g) in export.gauges.items()))

    res = run_validation(robot, traj, samples=args.samples, duration=args.duration, timestep=args.timestep)
    idr, rep, pd, pc = res.inverse_dynamics, res.replay, res.replay_pd, res.pinocchio
    np.set_printoptions(precision=2)
    print(f"\n1. inverse dynamics, {idr.t.size} samples of the {traj.duration:.3f}-s paper-like trajectory")
    print(f"   peak efforts ours         : {np.abs(idr.ours).max(axis=0)}  (N·m, N·m, N·m, N)")
    print(f"   max |Δτ| / max |τ|        : {idr.relative_error}")
    print(f"   max |Δτ|                  : {idr.max_abs_error}")
    print(f"   closure violation at states {idr.closure_violation:.1e} m, "
          f"projection residual {idr.lstsq_residual:.1e}")
    print(f"\n2. MuJoCo replay over {args.duration:g} s, RK4, h = {rep.timestep:g} s, "
          f"solref = {rep.solref}, solimp = {rep.solimp}")
    print(f"   open loop (feedforward only): max |q_a − q_a,ref| = {rep.max_error} (rad, rad, rad, m)")
    if pd is not None:
        print(f"   with PD (30 rad/s)          : max |q_a − q_a,ref| = {pd.max_error}")
    print(f"   closure violation during the run ≤ {rep.closure_violation:.1e} m; {rep.seconds:.1f} s wall")
    print("\n3. MJCF read by pin.buildModelAndConstraintsFromMJCF")
    print(f"   mass matrix: max |ΔM| = {pc.mass_matrix_error:.1e} (max |M| = {pc.mass_matrix_scale:.2f}) "
          f"over {pc.n_configurations} closed-loop configurations")
    print(f"   closure residual of its constraints at our configurations: {pc.closure_residual:.1e} m")
    print(f"   efforts with its own constraint models: max |Δτ| / max |τ| = {pc.effort_relative_error}")

    fig = comparison_figure(res, args.out / "mujoco_validation.png")
    print(f"\nfigure: {fig}   ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
