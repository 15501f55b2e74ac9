"""The paper's Fig. 3 before and after balancing: static input torques over the workspace.

    python examples/torque_maps.py [OUT_DIR]      # default: examples/figures
"""

import argparse
from pathlib import Path

import numpy as np

import paminsa_pin as pp
from paminsa_pin.plots import default_vmax, torque_map_figure

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("out", nargs="?", type=Path, default=Path(__file__).parent / "figures",
                    help="folder for the figures (default: examples/figures)")
out = parser.parse_args().out
params = pp.PaminsaParameters.paper()
balanced = pp.balance(params, "joint7")
maps = {
    "unbalanced": pp.static_torque_map(np.pi / 3, -0.3, resolution=200, params=params),
    "balanced": pp.static_torque_map(np.pi / 3, -0.3, resolution=200, params=balanced),
}
vmax = default_vmax(maps["unbalanced"])
notes = {
    "unbalanced": f"Colours clipped at ±{vmax:.3g} N·m (the 90th percentile; arrows on the colour bar); the true "
                  "extrema inside the boundary are printed under each panel.",
    "balanced": f"All values are round-off: the machine is balanced (same ±{vmax:.3g} N·m scale).",
}
for label, tmap in maps.items():
    path = torque_map_figure(tmap, f"Static input torques ({label}), θ = 60°, z = −0.3 m", vmax=vmax,
                             path=out / f"fig3_{label}.png", note=notes[label])
    print(f"{path}: max |τ1..3| = {max(tmap.max_abs(j) for j in range(3)):.4g} N·m inside the boundary")
print(f"counterweight at joint 7: {balanced.counterweights[0].mass:.4f} kg per leg")
