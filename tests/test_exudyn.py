"""EXUDYN as the second independent engine, the ADAMS way: motion drivers on q_a(t) whose
reactions are the efforts, and a forward replay driven by our efforts.

The runs are shared through module-scoped fixtures (each EXUDYN run takes seconds).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import paminsa_pin as pp
from paminsa_pin import exudyn_engine as ee
from paminsa_pin import validate
from paminsa_pin.geometry import wrap

requires_exudyn = pytest.mark.skipif(
    importlib.util.find_spec("exudyn") is None,
    reason="EXUDYN extra not installed: pip install paminsa-pin[exudyn]",
)

#: a second trajectory through several waypoints (x, y, θ, z): three segments, 3.08 s at 1 m/s²
WAYPOINTS = [[-0.05, -0.05, -0.2, -0.5], [0.08, 0.0, 0.3, -0.35], [0.0, 0.1, -0.1, -0.45],
             [-0.06, 0.02, 0.2, -0.3]]
#: bound on the largest error relative to each peak at dt = 1 ms, outside the jerk windows
BOUND = 1e-4
#: and inside them, where generalized-α answers the jump of the quintic's jerk with a first-order
#: spike, first order in dt (measured up to 3.4e-3 of the peak along the paper-like trajectory and
#: 9.5e-3 at the waypoints, where the jerk jumps from one segment's arrival value to the next one's
#: departure value)
WINDOW_BOUND = 1e-2


@pytest.fixture(scope="module")
def machines():
    paper = pp.PaminsaParameters.paper()
    return {"paper": pp.Paminsa(paper), "balanced": pp.Paminsa(pp.balance(paper, "joint7"))}


@pytest.fixture(scope="module")
def trajectories(machines):
    return {(name, kind): (pp.trajectory.paper_like(r.params) if kind == "paper_like"
                           else pp.trajectory.through(WAYPOINTS, r.params))
            for name, r in machines.items() for kind in ("paper_like", "waypoints")}


@pytest.fixture(scope="module")
def runs(machines, trajectories):
    """Imposed-motion agreements, computed once per (machine, trajectory, dt)."""
    cache = {}

    def get(name, kind, dt):
        key = (name, kind, dt)
        if key not in cache:
            robot, traj = machines[name], trajectories[(name, kind)]
            cache[key] = ee.agreement(robot, traj, validate.exudyn_inverse_dynamics(robot, traj, dt))
        return cache[key]

    return get


CASES = [(name, kind) for name in ("paper", "balanced") for kind in ("paper_like", "waypoints")]

#: two trajectories through the regular region at 3 m/s² (the stated limit), other than those
#: above: one segment across the region (diagonal, rising, turning by −35°; 0.84 s) and two
#: segments with a turn at the middle waypoint, where the jerk jumps from one segment to the next
FAST = {"across": [[-0.1, 0.05, 0.25, -0.6], [0.06, -0.08, -0.35, -0.3]],
        "turn": [[0.0, 0.0, 0.0, -0.4], [0.08, -0.05, 0.35, -0.5], [0.02, 0.06, -0.25, -0.38]]}


@requires_exudyn
@pytest.mark.parametrize("name", ["paper", "balanced"])
@pytest.mark.parametrize("kind", list(FAST))
def test_default_step_holds_the_bound_at_3_m_per_s2(machines, name, kind):
    """The stated agreement (docs/validation.md): at the default step (0.5 ms) ≤ 1e-4 of each
    actuator's peak outside the jerk windows along trajectories of the regular region at 3 m/s²
    (measured ≤ 3e-5; 1 ms gives up to 1.5e-4 there), the windows ≤ 1e-2 (measured 6.9e-3)."""
    robot = machines[name]
    traj = pp.trajectory.through(FAST[kind], robot.params, max_acceleration=3.0)
    assert traj.peak_linear_acceleration == pytest.approx(3.0, rel=1e-9)
    lo, hi = np.array(pp.geometry.REGULAR_REGION).T
    assert np.all((traj.pose >= lo) & (traj.pose <= hi))
    assert pp.geometry.regular_mask(robot.params, traj.pose, 1e4).all()
    run = ee.inverse_dynamics(robot, traj)
    assert run.settings.dt == ee.DEFAULT_DT == 5e-4
    a = ee.agreement(robot, traj, run)
    print(f"{name}/{kind} at 3 m/s²: outside {a.outside}, windows {a.windows}, {run.seconds:.1f} s")
    assert np.all(a.outside <= ee.AGREEMENT_BOUND), a.outside
    assert np.all(a.windows <= WINDOW_BOUND), a.windows
    # the windows are the 5 ms after each jump: 11 samples each at 0.5 ms
    starts = {x for seg in traj.segments for x in (seg.t0, seg.t1)}
    assert a.in_windows.sum() == pytest.approx(11 * len(starts), abs=len(starts))


@requires_exudyn
@pytest.mark.parametrize("name, kind", CASES)
def test_imposed_motion_efforts_equal_inverse_dynamics(runs, trajectories, name, kind):
    a = runs(name, kind, 1e-3)
    traj = trajectories[(name, kind)]
    run = a.run
    assert run.t[0] == 0.0 and np.allclose(np.diff(run.t), 1e-3, rtol=0, atol=1e-12)
    assert run.t[-1] >= traj.duration + ee.JERK_WINDOW - 1e-12  # the window after the arrival is recorded
    assert run.tau.shape == (run.t.size, 4) and np.all(np.isfinite(run.tau))
    # 5 ms after every departure and arrival (an arrival may be the next departure): ~5 samples each
    starts = {x for s in traj.segments for x in (s.t0, s.t1)}
    assert a.in_windows.sum() == pytest.approx(5 * len(starts), abs=len(starts))
    print(f"{name}/{kind}: outside {a.outside}, windows {a.windows}")
    assert np.all(a.outside <= BOUND), a.outside
    assert np.all(a.windows <= WINDOW_BOUND), a.windows
    assert run.settings.closures == "independent" and run.settings.closure_rows == 20


@requires_exudyn
@pytest.mark.parametrize("name", ["paper", "balanced"])
def test_second_order_in_the_step(runs, name):
    coarse, fine = runs(name, "paper_like", 1e-3), runs(name, "paper_like", 5e-4)
    ratio = coarse.outside / fine.outside
    print(f"{name}: 1 ms {coarse.outside}, 0.5 ms {fine.outside}, ratio {ratio}")
    assert np.all(ratio >= 3.0), ratio
    assert np.all(fine.outside <= BOUND / 4)


@requires_exudyn
def test_balanced_machine_holds_at_rest_without_motor_torques(runs):
    """At rest (t = 0) EXUDYN's drivers of the balanced machine carry no torque (M1–M3), the
    paper set's do; M4 carries the weight, with the counterweights."""
    paper, balanced = runs("paper", "paper_like", 1e-3), runs("balanced", "paper_like", 1e-3)
    print(f"at rest: paper {paper.run.tau[0]}, balanced {balanced.run.tau[0]}")
    assert np.all(np.abs(balanced.run.tau[0, :3]) <= 1e-9)
    assert np.all(np.abs(paper.run.tau[0, :3]) >= 0.3)
    assert balanced.run.tau[0, 3] == pytest.approx(balanced.reference[0, 3], rel=1e-12)
    assert balanced.run.tau[0, 3] > paper.run.tau[0, 3] + 50.0


@requires_exudyn
def test_reduced_and_full_closure_sets_agree(machines, trajectories, runs):
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    reduced = runs("paper", "paper_like", 1e-3)
    full = ee.inverse_dynamics(robot, traj, 1e-3, closures="full", duration=0.05)  # dense LU: slow
    n = full.t.size
    assert full.settings.closure_rows == 33 and full.settings.linear_solver == "EigenDense"
    assert np.array_equal(full.t, reduced.run.t[:n])
    rel = np.abs(full.tau - reduced.run.tau[:n]).max(axis=0) / reduced.peak
    print(f"reduced vs full: {rel}")
    assert np.all(rel <= 1e-6), rel


@requires_exudyn
@pytest.mark.parametrize("closures, redundant", [("independent", 0), ("full", 13)])
def test_closure_rows_leave_four_degrees_of_freedom(machines, closures, redundant):
    robot = machines["balanced"]
    q0 = robot.configuration(pp.model.NOMINAL_POSE)
    m = ee.build_machine(robot, q0, closures=closures)
    dof = m.mbs.ComputeSystemDegreeOfFreedom(verbose=False)
    assert dof["degreeOfFreedom"] == 4 and dof["redundantConstraints"] == redundant
    assert m.closure_rows == (20 if closures == "independent" else 33)
    # 23 bodies: one per Pinocchio joint body, the massless B5 a Cardan joint; same total mass
    assert len(m.body_of) - 1 == 23
    assert sum(m.mbs.GetObjectParameter(b, "mass") for j, b in m.body_of.items() if j) == \
        pytest.approx(robot.total_mass, rel=1e-14)


@requires_exudyn
def test_row_set_kept_for_the_run(machines, trajectories):
    """Along the paper-like trajectory the project's lever-arm choice switches legs; EXUDYN keeps
    the set whose passive Jacobian stays better conditioned over the whole run."""
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    q = robot.configuration(traj.pose)
    first = robot.row_sets.first(q)
    assert first.any() and not first.all()
    k, worst = ee.row_set_for(robot, q)
    assert worst[k] == worst.min() and worst.max() < 1e3


@pytest.fixture(scope="module")
def replay(machines, trajectories):
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    q0, v0, _ = robot.state(traj.pose[0], traj.pose_dot[0])

    def exact(t, state):  # at EXUDYN's own times
        return robot.inverse_dynamics(*traj.at(t))

    return robot, traj, (q0, v0), validate.exudyn_replay(robot, exact, (q0, v0), 1.0, 1e-3)


@requires_exudyn
def test_replay_with_exact_efforts_follows_the_trajectory(replay):
    robot, traj, (q0, _), run = replay
    assert run.t.size == 1001 and run.t[-1] == pytest.approx(1.0, abs=1e-12)
    ref = robot.inverse_geometry(traj.at(run.t)[0])
    err = np.abs(run.q_a - ref)
    err[:, :3] = np.abs(wrap(run.q_a[:, :3] - ref[:, :3]))
    print(f"replay: max |Δq_a| {err.max(axis=0)}, closures {run.closure_residual.max():.2e} m")
    assert err.max() <= 1e-5, err.max(axis=0)
    assert np.all(run.closure_residual <= 1e-9), run.closure_residual.max()
    # the tree configuration rebuilt from EXUDYN's body poses is the initial one
    assert np.abs(wrap(run.q[0] - q0)).max() <= 1e-12


@requires_exudyn
def test_replay_rebuilt_tree_is_on_the_loop_everywhere(replay):
    robot, traj, _, run = replay
    q = robot.configuration(traj.at(run.t[::100])[0])
    assert np.abs(wrap(run.q[::100] - q)).max() <= 1e-4  # the 24 joints follow the motion too


@requires_exudyn
def test_a_failed_solve_raises_and_prints_nothing(machines, trajectories, capfd):
    """Efforts 10⁴ times too large: EXUDYN's Newton fails; the run raises ConvergenceError and
    EXUDYN's own console banner ("DYNAMIC SOLVER FAILED") stays off stdout."""
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    q0, v0, _ = robot.state(traj.pose[0], traj.pose_dot[0])
    ts = np.arange(0.0, 0.1, 0.002)
    tau = 1e4 * robot.inverse_dynamics(*traj.at(ts))
    capfd.readouterr()
    with pytest.raises(pp.exceptions.ConvergenceError, match="EXUDYN's generalized-α failed"):
        ee.replay(robot, tau, (q0, v0), 0.05, 1e-3, effort_times=ts)
    assert capfd.readouterr().out == ""


CTRL_C_DURING_SOLVE = """
import os, signal, threading, time
import numpy as np, paminsa_pin as pp
from paminsa_pin import exudyn_engine as ee

solve = ee._solve
def interrupted_solve(*args):  # Ctrl-C 0.5 s into the solve (of about 8 s uninterrupted)
    threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    return solve(*args)
ee._solve = interrupted_solve
robot = pp.Paminsa()
traj = pp.trajectory.paper_like(robot.params)
q0, v0, _ = robot.state(traj.pose[0], traj.pose_dot[0])
ts = np.arange(0.0, 2.0, 0.002)
try:
    ee.replay(robot, robot.inverse_dynamics(*traj.at(ts)), (q0, v0), 2.0, 5e-4, effort_times=ts)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted", signal.getsignal(signal.SIGINT) is signal.default_int_handler)
"""


@requires_exudyn
def test_ctrl_c_during_a_solve_is_a_keyboard_interrupt(tmp_path):
    """Python would raise it in a load user function, which EXUDYN takes for a failed one (the
    interrupt became a ConvergenceError or was lost); it stops the solve instead, and the handler
    is Python's own again afterwards."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    p = subprocess.run([sys.executable, "-c", CTRL_C_DURING_SOLVE], capture_output=True, text=True, env=env,
                       cwd=tmp_path, timeout=300)
    assert (p.returncode, p.stdout) == (0, "interrupted True\n"), p.stderr


@requires_exudyn
def test_replay_takes_sampled_efforts(machines, trajectories):
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    q0, v0, _ = robot.state(traj.pose[0], traj.pose_dot[0])
    ts = np.arange(0.0, 0.1, 0.002)
    tau = robot.inverse_dynamics(*traj.at(ts))
    run = ee.replay(robot, tau, (q0, v0), 0.05, 1e-3, effort_times=ts)
    ref = robot.inverse_geometry(traj.at(run.t)[0])
    assert np.abs(wrap(run.q_a - ref)).max() <= 1e-6 and run.closure_residual.max() <= 1e-9


@requires_exudyn
def test_bad_input_is_refused(machines, trajectories):
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    q0 = robot.configuration(traj.pose[0])
    with pytest.raises(ValueError, match="violates the closures"):
        ee.build_machine(robot, q0 + 0.01)
    with pytest.raises(ValueError, match="closures must be one of"):
        ee.inverse_dynamics(robot, traj, closures="some")
    with pytest.raises(ValueError, match="dt must be"):
        ee.inverse_dynamics(robot, traj, dt=0.0)
    with pytest.raises(ValueError, match="spectral_radius"):
        ee.replay(robot, lambda t, s: np.zeros(4), (q0, np.zeros(24)), 0.01, 1e-3, spectral_radius=1.5)
    with pytest.raises(ValueError, match="other machine parameters"):
        ee.inverse_dynamics(machines["balanced"], traj)
    with pytest.raises(ValueError, match="effort_times"):
        ee.replay(robot, np.zeros((3, 4)), (q0, np.zeros(24)), 0.01, 1e-3)

    def bad(t, state):
        return np.full(4, np.nan) if t > 0.002 else robot.static_torques(traj.pose[0])

    with pytest.raises(ValueError, match=r"efforts at t = 0.003 s must be 4 finite values"):
        ee.replay(robot, bad, (q0, np.zeros(24)), 0.005, 1e-3)


@requires_exudyn
def test_summary_and_figure(machines, trajectories, runs, tmp_path):
    robot, traj = machines["paper"], trajectories[("paper", "paper_like")]
    results = ee.ValidationRuns(robot, traj, (runs("paper", "paper_like", 1e-3), runs("paper", "paper_like", 5e-4)))
    s = json.loads(json.dumps(ee.summary(results)))
    assert [r["dt_s"] for r in s["runs"]] == [1e-3, 5e-4]
    assert s["runs"][0]["relative_error_outside_windows"] == results.agreements[0].outside.tolist()
    assert s["closure_rows"] == 20 and s["window_s"] == 0.005
    assert "| 1 ms |" in ee.table(s) and "| 0.5 ms |" in ee.table(s)
    from PIL import Image

    path = ee.validation_figure(results, tmp_path / "exudyn_validation.png")
    with Image.open(path) as im:
        assert im.size == (1320, 1080)


def test_without_exudyn_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "exudyn", None)  # import exudyn now raises ImportError
    with pytest.raises(ImportError, match=r"paminsa-pin\[exudyn\]"):
        ee._exudyn()
