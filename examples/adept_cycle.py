"""The Adept cycle under the default actuator limits: cycle times and the efforts along the optimal one.

    python examples/adept_cycle.py [OUT_DIR]      # default: examples/figures

Prints the README's table (the paper's set and its joint-7-balanced version, payloads 0, 1 and
2 kg at the platform centre, time-optimal and scaled timing) and writes
``adept_cycle_efforts.png``: the efforts and speeds against their limits along the paper set's
time-optimal cycle without payload.
"""

import argparse
from pathlib import Path

import paminsa_pin as pp
from paminsa_pin.cycle import adept_cycle_time
from paminsa_pin.plots import plot_cycle_efforts

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("out", nargs="?", type=Path, default=Path(__file__).parent / "figures",
                    help="folder for the figure (default: examples/figures)")
out = parser.parse_args().out
limits = pp.ActuatorLimits.default()
paper = pp.PaminsaParameters.paper()
machines = {"paper set": pp.Paminsa(paper), "joint-7 balanced": pp.Paminsa(pp.balance(paper, "joint7"))}
print(f"limits: effort {limits.effort} (N·m, N·m, N·m, N), speed {limits.speed} (rad/s, rad/s, rad/s, m/s)")
print("| machine | payload [kg] | time-optimal [s] | picks/min | binds | scaled [s] | picks/min | binds |")
print("|---|---|---|---|---|---|---|---|")
first = None
for name, robot in machines.items():
    for mass in (0.0, 1.0, 2.0):
        payload = pp.Payload(mass=mass) if mass else None
        fast = adept_cycle_time(robot, limits, payload)
        smooth = adept_cycle_time(robot, limits, payload, method="scaled")
        first = first or fast
        print(f"| {name} | {mass:g} | {fast.duration:.4f} | {fast.picks_per_minute:.1f} | "
              f"{fast.binding[1]} of {fast.binding[0]} | {smooth.duration:.4f} | {smooth.picks_per_minute:.1f} | "
              f"{smooth.binding[1]} of {smooth.binding[0]} |")
path = plot_cycle_efforts(first, out / "adept_cycle_efforts.png")
print(f"{path}: efforts and speeds along the paper set's time-optimal cycle, no payload")
