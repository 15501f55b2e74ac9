"""Validate the closed-loop dynamics of the PAMINSA the paper's way, with EXUDYN in the role of ADAMS.

On the paper's parameters (or ``--balanced``: 2.783 kg at joint 7 of each leg) and the
paper-like trajectory, EXUDYN imposes q_a(t) on the four actuators through motion drivers
(index-3 generalized-α, hard constraints, the 20 independent closure rows) and its drivers'
reactions are compared with our closed-loop inverse dynamics at two step sizes. The 5 ms after
each departure and arrival of a segment, where the quintic's jerk jumps, are reported apart.

Writes ``exudyn_validation.png`` (the paper's Figs. 6–7) and prints the agreement table.

    python examples/exudyn_validation.py [--out DIR] [--balanced] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from paminsa_pin import exudyn_engine
from paminsa_pin.balancing import balance
from paminsa_pin.model import Paminsa
from paminsa_pin.parameters import PaminsaParameters
from paminsa_pin.trajectory import paper_like


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("examples/figures"), help="output directory")
    ap.add_argument("--balanced", action="store_true", help="the machine balanced at joint 7 (pp.balance)")
    ap.add_argument("--dt", type=float, nargs="+", default=[1e-3, 5e-4], help="EXUDYN steps, s")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON (SI units)")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    params = PaminsaParameters.paper()
    robot = Paminsa(balance(params, "joint7") if args.balanced else params)
    results = exudyn_engine.validation_runs(robot, paper_like(robot.params), dts=args.dt)
    s = exudyn_engine.summary(results)
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(f"{s['engine']}: {s['method']}")
        print(f"  closures: {s['closure_rows']} independent rows (row set {s['row_set']}, worst cond(J_p) "
              f"{min(s['row_set_condition']):.0f}); generalized-α ρ∞ = {s['spectral_radius']:g}, "
              f"Newton tolerance {s['newton_tolerance']:g}, {s['linear_solver']}")
        print(f"  paper-like trajectory, {s['trajectory_duration_s']:.4f} s; peak efforts "
              + ", ".join(f"{x:.4g}" for x in s["peak_efforts"]) + " (N·m, N·m, N·m, N)")
        print(f"\nlargest |τ_EXUDYN − τ| / max|τ| per actuator, outside the {s['window_s'] * 1e3:g}-ms windows "
              "after each departure/arrival, and inside them:\n")
        print(exudyn_engine.table(s))
        if "convergence_ratio_outside_windows" in s:
            print("\nhalving the step divides the error by "
                  + ", ".join(f"{x:.1f}" for x in s["convergence_ratio_outside_windows"]) + " (M1..M4)")
    fig = exudyn_engine.validation_figure(results, args.out / "exudyn_validation.png")
    print(f"\nfigure: {fig}   ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
