"""Shared fixtures and helpers of the paminsa_pin test suite.

* ``robot``: one :class:`paminsa_pin.model.Paminsa` of the paper's set for the whole session;
* ``params``: the paper's parameter set;
* ``random_poses`` / :func:`regular_poses`: ≥ 500 random poses of the regular test region
  (docs/index.md#regular-test-region: |x|, |y| ≤ 0.15 m, |θ| ≤ 60°, z ∈ [−0.7, −0.2] m), fixed
  seed, without the few poses within 5 cm of an actuator axis or with cond(J_a[:3, :3]) > 1e3;
* hypothesis strategies :func:`poses_in` (any box), :data:`regular_pose` and :data:`wide_pose`;
* Dask: :func:`child_pids` (this process's children) and :func:`kill_a_busy_worker`.
"""

from __future__ import annotations

import os
import shutil
import signal
import threading
import time

import numpy as np
import pytest
from hypothesis import settings
from hypothesis import strategies as st

from paminsa_pin import geometry
from paminsa_pin.parameters import PaminsaParameters
from paminsa_pin.robot import Paminsa

# CI runs the property tests on a fixed sequence of examples (reproducible failures); a developer's
# run explores new ones and keeps what fails in .hypothesis/
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

SEED = 20050924  # DETC2005, 24–28 September 2005
N_DRAWS = 560
MIN_POSES = 500

#: the regular test region (docs/index.md#regular-test-region): (low, high) of x, y, θ, z
REGULAR_BOX = ((-0.15, 0.15), (-0.15, 0.15), (-np.pi / 3, np.pi / 3), (-0.7, -0.2))
#: a wider box with unreachable and singular poses (docs/index.md#regular-test-region: z up to
#: −0.1 or down to −0.8, and beyond: rotations up to ±180°, legs folding or over-stretching)
WIDE_BOX = ((-0.35, 0.35), (-0.35, 0.35), (-np.pi, np.pi), (-1.3, 0.3))

#: reference poses of docs/reference-poses.md
H0 = np.array([0.0, 0.0, 0.0, -0.3])
S = np.array([0.05, -0.03, np.pi / 3, -0.3])
POSE_RATES = np.array([0.3, -0.2, 0.5, 0.1])


def regular_poses(params: PaminsaParameters | None = None, n_draws: int = N_DRAWS, seed: int = SEED) -> np.ndarray:
    """Uniform draws of the regular region, filtered (min X1 ≥ 0.05 m, cond ≤ 1e3); (N, 4)."""
    params = params or PaminsaParameters.paper()
    rng = np.random.default_rng(seed)
    lo, hi = np.array(REGULAR_BOX).T
    poses = lo + (hi - lo) * rng.random((n_draws, 4))
    x1, rho = leg_distances(params, poses)
    cond = np.linalg.cond(geometry.actuation_jacobian(params, poses)[:, :3, :3])
    lo, hi = params.rho_range
    # Not in the brief's filter, but needed (docs/index.md#regular-test-region): about 6e-5 of
    # the region (z ≈ −0.2 with some X1 < 0.08 m) folds a pantograph, |P8P5| < l_B4 − l_B8;
    # leg_geometry would raise a WorkspaceError there (correctly).
    reachable = ((rho > lo * (1 + 1e-6)) & (rho < hi * (1 - 1e-6))).all(axis=1)
    return poses[(x1.min(axis=1) >= 0.05) & (cond <= 1e3) & reachable]


def leg_distances(params: PaminsaParameters, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """X1 (distance of P5_k from its axis) and ρ = |P8P5| per leg, (N, 3) each, never raising."""
    d = geometry.platform_points(params, poses)[..., :2] - geometry.axis_points(params)[None]
    x1 = np.hypot(d[..., 0], d[..., 1])
    z5 = poses[:, 3:4] + params.l_B5
    return x1, np.hypot(x1 * params.k / (params.k - 1), z5)


def random_rates(n: int, seed: int = SEED + 1, scale=(0.3, 0.3, 1.0, 0.3)) -> tuple[np.ndarray, np.ndarray]:
    """Random pose rates and accelerations (N, 4): m/s and rad/s, m/s² and rad/s²."""
    rng = np.random.default_rng(seed)
    s = np.asarray(scale)
    return s * rng.uniform(-1, 1, (n, 4)), 3 * s * rng.uniform(-1, 1, (n, 4))


def angle_error(a, b) -> np.ndarray:
    """|a − b| with the θ column (index 2) wrapped to (−π, π]."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d[..., 2] = geometry.wrap(d[..., 2])
    return np.abs(d)


def qa_error(a, b) -> np.ndarray:
    """|q_a − q_a'| with the three actuator angles wrapped."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d[..., :3] = geometry.wrap(d[..., :3])
    return np.abs(d)


@pytest.fixture(scope="session")
def chromium() -> str:
    """Debian's Chromium for the real-browser tests (skipped, saying why, where it is missing)."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        reason = "Chromium not installed: apt-get install chromium"
        print(reason)
        pytest.skip(reason)
    return path


@pytest.fixture(scope="session")
def params() -> PaminsaParameters:
    return PaminsaParameters.paper()


@pytest.fixture(scope="session")
def robot() -> Paminsa:
    return Paminsa()


@pytest.fixture(scope="session")
def random_poses(params) -> np.ndarray:
    poses = regular_poses(params)
    assert poses.shape[0] >= MIN_POSES, f"only {poses.shape[0]} regular poses left after filtering"
    return poses


# ---------------------------------------------------------------------- hypothesis strategies
def poses_in(box=REGULAR_BOX) -> st.SearchStrategy:
    """Poses (4,) drawn in a box ((x_lo, x_hi), (y_lo, y_hi), (θ_lo, θ_hi), (z_lo, z_hi))."""
    return st.tuples(
        *(st.floats(lo, hi, allow_nan=False, allow_infinity=False) for lo, hi in box)
    ).map(lambda t: np.array(t, dtype=float))


regular_pose = poses_in(REGULAR_BOX)
wide_pose = poses_in(WIDE_BOX)
pose_rates = st.tuples(*(st.floats(-1.0, 1.0) for _ in range(4))).map(lambda t: np.array(t, dtype=float))


# ---------------------------------------------------------------------- Dask workers
def child_pids() -> set[int]:
    """Child processes of this one, but multiprocessing's resource tracker (it lives as long as we do)."""
    import psutil

    return {p.pid for p in psutil.Process().children(recursive=True)
            if "resource_tracker" not in " ".join(p.cmdline())}


def kill_a_busy_worker(client, work, *, busy=lambda: True, wait_s: float = 60.0):
    """Run ``work()`` in a thread and SIGKILL one of ``client``'s workers as soon as it has a task
    in flight (and ``busy()`` holds); return what ``work`` returned. Asserts that the worker was
    busy when killed, that the work ended, and that the nanny replaced it with a new process."""
    workers = client.run(os.getpid)  # address -> pid
    victim, pid = next(iter(workers.items()))
    result: dict = {}
    thread = threading.Thread(target=lambda: result.update(r=work()))
    thread.start()
    deadline = time.monotonic() + wait_s
    while not (busy() and client.processing().get(victim)) and time.monotonic() < deadline and thread.is_alive():
        time.sleep(0.005)
    in_flight = client.processing().get(victim)
    os.kill(pid, signal.SIGKILL)
    thread.join(timeout=300)
    assert in_flight, "the worker had no design in flight when it was killed"
    assert not thread.is_alive()
    client.wait_for_workers(len(workers), timeout=60)
    assert pid not in client.run(os.getpid).values()
    return result["r"]
