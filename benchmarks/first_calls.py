"""One process's first calls of every compiled function of the package, through its public API.

``python benchmarks/first_calls.py``: the batch and one-sample routes of the efforts, the
geometry and the tree states, the pose integrator and the design-study boundary, each once. Run
on an empty numba cache (``NUMBA_CACHE_DIR``) it compiles every kernel; on the cache it wrote, it
loads them: the benchmark ``compilation`` times the two (``harness.bench_compilation``).
"""

from __future__ import annotations

import numpy as np

import paminsa_pin as pp
from paminsa_pin.geometry import regular_region_poses
from paminsa_pin.study import boundary


def main() -> None:
    robot = pp.Paminsa()
    poses = regular_region_poses(robot.params, 4, seed=1)
    rates = np.full((4, 4), 0.1)
    robot.inverse_dynamics(poses, rates, rates)
    robot.inverse_dynamics(poses[0], rates[0], rates[0])
    robot.static_torques(poses)
    robot.static_torques(poses[0])
    robot.inverse_geometry(poses)
    robot.configuration(poses)
    robot.base_wrench(poses, rates, rates)
    robot.dexterity(poses)
    q, v = robot.state(poses[0], rates[0])[:2]
    tau = robot.static_torques(poses[0])
    for integrator in ("pose", "kkt"):
        pp.simulate(robot, lambda t, state: tau, (q, v), 0.004, 0.002, integrator=integrator)
    X1 = np.full(3, 0.2)
    pp.geometry.point9(robot.params, X1, X1 / 4, np.full(3, -0.3))
    pp.geometry.platform_points(robot.params, poses)
    boundary.regular_nominal_mask(robot.params, poses, robot.max_condition)
    boundary.singularity_free_radius(robot.params, robot.max_condition, directions=8, method="compiled")


if __name__ == "__main__":
    main()
