"""Benchmark harness of paminsa_pin: medians of time.perf_counter, every figure a ratio.

Every item is measured in the same process as its baseline (one bare ``pin.rnea`` or
``pin.computeGeneralizedGravity`` on the PAMINSA tree, or the analytic route for the naive
finite-difference baselines), so the ratios do not depend on the machine's absolute speed.

Each item is a dict ``{name, value, unit, ratio, ratio_of, target, met, ...}``: ``ratio`` is the
figure compared with ``target`` (a string such as ``"<= 10"``; ``None`` for context items,
then ``met`` is ``None`` too) unless ``target_on`` says the target is on ``value``.
"""

from __future__ import annotations

import datetime
import math
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin


# ---------------------------------------------------------------------------- timing
def median_time(fn, *, repeat: int = 7, number: int = 1, warmup: int = 1) -> float:
    """Median over ``repeat`` runs of the wall time of ``number`` calls of fn, per call (s)."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def calibrated_number(fn, target_s: float = 0.02) -> int:
    """Calls of fn per timing run so one run lasts about ``target_s``."""
    t0 = time.perf_counter()
    fn()
    dt = max(time.perf_counter() - t0, 1e-7)
    return max(1, int(target_s / dt))


def micro(fn, *, repeat: int = 7, target_s: float = 0.02) -> float:
    """Median per-call time (s) of a fast function, with a calibrated inner loop."""
    for _ in range(50):
        fn()
    return median_time(fn, repeat=repeat, number=calibrated_number(fn, target_s), warmup=0)


# ---------------------------------------------------------------------------- machine
def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine() -> dict:
    import scipy

    return {
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "pinocchio": pin.__version__,
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }


# ---------------------------------------------------------------------------- helpers
def _check(ratio_or_value: float, target: str | None):
    if target is None:
        return None
    op, bound = target.split()
    bound = float(bound)
    return {"<=": ratio_or_value <= bound, "<": ratio_or_value < bound,
            ">=": ratio_or_value >= bound, ">": ratio_or_value > bound}[op]


def item(name, value, unit, ratio, ratio_of, target=None, *, target_on="ratio", **extra) -> dict:
    checked = ratio if target_on == "ratio" else value
    return {"name": name, "value": float(value), "unit": unit, "ratio": float(ratio), "ratio_of": ratio_of,
            "target": target, "target_on": target_on if target else None,
            "met": _check(checked, target), **extra}


class Context:
    """The robot, its baselines and the shared inputs, built once."""

    def __init__(self, quick: bool):
        from paminsa_pin import trajectory
        from paminsa_pin.geometry import NOMINAL_POSE, regular_region_poses
        from paminsa_pin.robot import Paminsa

        self.quick = quick
        self.rep = 3 if quick else 7
        self.robot = Paminsa()
        self.traj = trajectory.paper_like(self.robot.params)
        self.q0 = self.robot.configuration(NOMINAL_POSE)
        m = self.robot.model
        d = m.createData()
        rng = np.random.default_rng(0)
        v, a = rng.standard_normal(m.nv), rng.standard_normal(m.nv)
        q = self.q0
        self._base = {"rnea": lambda: pin.rnea(m, d, q, v, a),
                      "gravity": lambda: pin.computeGeneralizedGravity(m, d, q)}
        self.measured = {"rnea": [], "gravity": []}
        self.poses = regular_region_poses(self.robot.params, 200 if quick else 1000, seed=1)


    def base(self, kind: str) -> float:
        """Re-measure a baseline (s per call) right before the item that divides by it."""
        t = micro(self._base[kind], repeat=self.rep)
        self.measured[kind].append(t)
        return t

    @property
    def rnea(self) -> float:
        return self.base("rnea")

    @property
    def gravity(self) -> float:
        return self.base("gravity")


# ---------------------------------------------------------------------------- items
def bench_inverse_dynamics(c: Context) -> list[dict]:
    tr, r = c.traj, c.robot
    n = len(tr) if not c.quick else 300
    p, pd, pdd = tr.pose[:n], tr.pose_dot[:n], tr.pose_ddot[:n]
    t = median_time(lambda: r.inverse_dynamics(p, pd, pdd), repeat=c.rep) / n
    tc = median_time(lambda: r.inverse_dynamics(p, pd, pdd, method="constraints"), repeat=c.rep) / n
    k = n // 2
    t1 = micro(lambda: r.inverse_dynamics(p[k], pd[k], pdd[k]), repeat=c.rep)
    return [item("closed-loop inverse dynamics per sample", t * 1e6, "us", t / c.rnea, "bare pin.rnea",
                 "<= 3", samples=n, method="closed_form"),
            item("closed-loop inverse dynamics per sample, constraint route", tc * 1e6, "us", tc / c.rnea,
                 "bare pin.rnea", None, samples=n, method="constraints"),
            item("closed-loop inverse dynamics, one sample per call", t1 * 1e6, "us", t1 / c.rnea,
                 "bare pin.rnea", "<= 5", method="closed_form", stretch="<= 3")]


def bench_base_wrench(c: Context) -> list[dict]:
    """The wrench on the base along the paper-like trajectory (batched), per sample, and the peak
    shaking of the whole trajectory (context)."""
    from paminsa_pin import wrench

    tr, r = c.traj, c.robot
    n = len(tr) if not c.quick else 300
    p, pd, pdd = tr.pose[:n], tr.pose_dot[:n], tr.pose_ddot[:n]
    t = median_time(lambda: r.base_wrench(p, pd, pdd), repeat=c.rep) / n
    tp = median_time(lambda: wrench.peak_shaking(r, tr), repeat=c.rep)
    return [item("base wrench per sample", t * 1e6, "us", t / c.rnea, "bare pin.rnea", "<= 3", samples=n),
            item("peak shaking along the paper-like trajectory", tp * 1e3, "ms", tp / len(tr) / c.rnea,
                 "bare pin.rnea (per sample)", None, samples=len(tr))]


def bench_statics(c: Context) -> list[dict]:
    from paminsa_pin import maps

    r = c.robot
    n = c.poses.shape[0]
    t = median_time(lambda: r.static_torques(c.poses), repeat=c.rep) / n
    tc = median_time(lambda: r.static_torques(c.poses, method="constraints"), repeat=c.rep) / n
    pose = c.poses[n // 2]
    t1 = micro(lambda: r.static_torques(pose), repeat=c.rep)
    out = [item("static efforts per pose", t * 1e6, "us", t / c.gravity, "bare pin.computeGeneralizedGravity",
                "<= 10", poses=n, method="closed_form"),
           item("static efforts per pose, constraint route", tc * 1e6, "us", tc / c.gravity,
                "bare pin.computeGeneralizedGravity", None, poses=n, method="constraints"),
           item("static efforts, one pose per call", t1 * 1e6, "us", t1 / c.gravity,
                "bare pin.computeGeneralizedGravity", "<= 5", method="closed_form")]
    res = 60 if c.quick else 200
    t0 = time.perf_counter()
    tm = maps.static_torque_map(resolution=res, robot=None, progress=False)
    wall = time.perf_counter() - t0
    nvalid = int(tm.valid.sum())
    out.append(item(f"Fig.-3 torque map {res}x{res} end to end", wall, "s",
                    wall / max(nvalid, 1) / c.gravity, "bare pin.computeGeneralizedGravity (per valid pose)",
                    None, valid_poses=nvalid, per_pose_us=wall / max(nvalid, 1) * 1e6))
    return out


def bench_paper(c: Context) -> list[dict]:
    from paminsa_pin.paper.model import PaperModel
    from paminsa_pin.trajectory import paper_like

    pm = PaperModel(c.robot.params)
    n = 2000 if c.quick else 10_000
    tr = paper_like(c.robot.params, rate=n / 1.7784)
    p, pd, pdd = tr.pose[:n], tr.pose_dot[:n], tr.pose_ddot[:n]
    n = p.shape[0]
    t = median_time(lambda: pm.inverse_dynamics(p, pd, pdd), repeat=c.rep) / n
    return [item("paper model inverse dynamics per sample (vectorized)", t * 1e6, "us", t / c.rnea,
                 "bare pin.rnea", "< 1", samples=n)]


def bench_inverse_geometry(c: Context) -> list[dict]:
    from paminsa_pin.geometry import inverse_geometry

    n = 10_000 if c.quick else 100_000
    reps = math.ceil(n / c.poses.shape[0])
    p = np.tile(c.poses, (reps, 1))[:n]
    t = median_time(lambda: inverse_geometry(c.robot.params, p), repeat=c.rep) / n
    t1 = micro(lambda: inverse_geometry(c.robot.params, c.poses[0]), repeat=c.rep)
    return [item("inverse geometry per pose (vectorized)", t * 1e6, "us", t / c.rnea, "bare pin.rnea", "<= 0.3",
                 poses=n, poses_per_s=1.0 / t),
            item("inverse geometry, one pose per call", t1 * 1e6, "us", t1 / c.rnea, "bare pin.rnea", None)]


class MujocoSteps:
    """MuJoCo's ``mj_step`` on the project's MJCF (``to_mjcf(timestep=1e-3)``, RK4, 11 soft
    equalities), held at H0 by the static efforts and reset to its keyframe every 100 steps."""

    def __init__(self, robot):
        import mujoco

        from paminsa_pin.export import to_mjcf
        from paminsa_pin.geometry import NOMINAL_POSE

        self.mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(to_mjcf(robot.params, robot=robot, timestep=1e-3))
        self.data = mujoco.MjData(self.model)
        self.hold = robot.static_torques(NOMINAL_POSE)

    def reset(self) -> None:
        self.mujoco.mj_resetDataKeyframe(self.model, self.data, 0)
        self.data.ctrl[:] = self.hold
        self.mujoco.mj_forward(self.model, self.data)

    def steps(self) -> None:
        """100 steps from the keyframe."""
        self.reset()
        step, m, d = self.mujoco.mj_step, self.model, self.data
        for _ in range(100):
            step(m, d)

    def per_step(self, repeat: int) -> float:
        return median_time(self.steps, repeat=repeat) / 100

    def steps_for(self, n: int):
        """A function that takes n steps (in runs of 100 from the keyframe, n a multiple of 100)."""
        runs = max(1, round(n / 100))

        def run() -> None:
            for _ in range(runs):
                self.steps()

        return run

    def per_inverse(self, repeat: int) -> float:
        self.reset()
        m, d, inverse = self.model, self.data, self.mujoco.mj_inverse
        return micro(lambda: inverse(m, d), repeat=repeat)


def _pinocchio_floor(robot, q, v, steps: int):
    """A function that makes, ``steps`` times, the Pinocchio calls that one pose-integrator RK4 step
    would make on Pinocchio's Python API, and nothing else: four ``crba`` + ``rnea`` pairs (one
    ``crba`` in the WORLD convention and the potential energy, as for the recorded stage), from a
    Python loop (the compiled pass of ``paminsa_pin._tree_kernel`` does their work)."""
    m = robot.model
    d = m.createData()
    crba, rnea, potential, world = pin.crba, pin.rnea, pin.computePotentialEnergy, pin.Convention.WORLD
    a0 = np.zeros(m.nv)

    def run() -> None:
        for _ in range(steps):
            crba(m, d, q, world)
            potential(m, d)
            rnea(m, d, q, v, a0)
            for _ in range(3):
                crba(m, d, q)
                rnea(m, d, q, v, a0)

    return run


def bench_simulation(c: Context) -> list[dict]:
    from paminsa_pin.simulation import simulate, trajectory_efforts

    r, tr = c.robot, c.traj
    duration = 0.1 if c.quick else 0.5
    dt = 1e-3
    steps = round(duration / dt)
    q, v, _ = r.state(tr.pose[0], tr.pose_dot[0])
    exact = trajectory_efforts(r, tr, duration, dt)  # precomputed: a table lookup per stage
    ts = np.arange(0.0, duration + 1e-9, 0.02)  # 50 Hz samples
    samples = r.inverse_dynamics(*tr.at(ts))
    rep = 3 if c.quick else 5

    def per_step(**kw) -> float:
        return median_time(lambda: simulate(r, kw.pop("efforts", exact), (q, v), duration, dt, **kw),
                           repeat=rep) / steps

    t_exact = per_step()
    t_sampled = median_time(lambda: simulate(r, samples, (q, v), duration, dt, effort_times=ts), repeat=rep) / steps
    t_track = median_time(lambda: simulate(r, samples, (q, v), duration, dt, effort_times=ts, reference=tr),
                          repeat=rep) / steps
    t_kkt = per_step(integrator="kkt") if not c.quick else None
    out = [item("simulate with 50 Hz sampled efforts / with exact stage efforts", t_sampled * 1e6, "us per step",
                t_sampled / t_exact, "simulate with exact efforts (per RK4 step)", "<= 1.5", simulated_s=duration),
           item("simulate, tracking mode with 50 Hz efforts / exact stage efforts", t_track * 1e6, "us per step",
                t_track / t_exact, "simulate with exact efforts, open loop (per RK4 step)", "<= 1.5",
                simulated_s=duration, gains=[1.0e4, 200.0]),
           item("RK4 step at 1 ms, pose integrator", t_exact * 1e6, "us", t_exact / c.rnea,
                "bare pin.rnea", None, simulated_s=duration, integrator="pose")]
    try:
        mj = MujocoSteps(r)
    except ImportError as exc:  # the MuJoCo extra is optional
        return [*out, {"name": "RK4 step at 1 ms / MuJoCo mj_step", "skipped": str(exc)}]
    # alternating repetitions: each times one 0.5-s run of ours (its set-up included) and as many
    # mj_step right after it, in both modes (a 0.1-s run would charge 7 µs of set-up to every step)
    pairs, long_steps = (9 if c.quick else 21), 500
    exact_long = trajectory_efforts(r, tr, long_steps * dt, dt)
    ours, theirs, floor = [], [], []
    run_mj = mj.steps_for(long_steps)
    run_floor = _pinocchio_floor(r, q, v, long_steps)
    simulate(r, exact_long, (q, v), long_steps * dt, dt)
    run_mj()
    for _ in range(pairs):
        t0 = time.perf_counter()
        simulate(r, exact_long, (q, v), long_steps * dt, dt)
        t1 = time.perf_counter()
        run_mj()
        t2 = time.perf_counter()
        run_floor()
        t3 = time.perf_counter()
        ours.append((t1 - t0) / long_steps)
        theirs.append((t2 - t1) / long_steps)
        floor.append((t3 - t2) / long_steps)
    ratios = [a / b for a, b in zip(ours, theirs)]
    floor_ratios = [a / b for a, b in zip(floor, theirs)]
    t_pose, t_mj = statistics.median(ours), statistics.median(theirs)
    out.append(item("RK4 step at 1 ms / MuJoCo mj_step on to_mjcf(timestep=1e-3)", t_pose * 1e6, "us",
                    statistics.median(ratios), "MuJoCo mj_step (RK4, 1 ms)", "<= 0.8", mj_step_us=t_mj * 1e6,
                    stretch="<= 0.5", integrator="pose", repetitions=pairs, steps_per_repetition=long_steps,
                    ratio_min=min(ratios), ratio_max=max(ratios),
                    note="median of the per-repetition ratios, our run and mj_step alternating"))
    out.append(item("a step's 4 crba + rnea pairs on Pinocchio's Python API alone / MuJoCo mj_step",
                    statistics.median(floor) * 1e6, "us", statistics.median(floor_ratios), "MuJoCo mj_step (RK4, 1 ms)",
                    None, ratio_min=min(floor_ratios), ratio_max=max(floor_ratios),
                    note="the Pinocchio calls a pose integrator on the Python API would make per step, nothing "
                         "else: what the compiled pass (paminsa_pin._tree_kernel) replaces"))
    if t_kkt is not None:
        out.append(item("RK4 step at 1 ms, KKT integrator / MuJoCo mj_step", t_kkt * 1e6, "us", t_kkt / t_mj,
                        "MuJoCo mj_step (RK4, 1 ms)", None, integrator="kkt"))
    k = len(tr) // 2
    t_id = micro(lambda: r.inverse_dynamics(tr.pose[k], tr.pose_dot[k], tr.pose_ddot[k]), repeat=c.rep)
    t_inv = mj.per_inverse(c.rep)
    out.append(item("inverse dynamics, one sample per call / MuJoCo mj_inverse", t_id * 1e6, "us", t_id / t_inv,
                    "MuJoCo mj_inverse (its 24-DOF soft model)", None, mj_inverse_us=t_inv * 1e6))
    return out


def bench_exudyn(c: Context) -> list[dict]:
    """Wall time of one EXUDYN imposed-motion run (motion drivers, 20 closure rows, dt = 1 ms) per
    simulated second, model building and the choice of the row set included."""
    import importlib.util

    name = "EXUDYN imposed-motion run (dt = 1 ms) per simulated second"
    if importlib.util.find_spec("exudyn") is None:
        return [{"name": name, "skipped": "exudyn not installed (pip install paminsa-pin[exudyn])"}]
    from paminsa_pin.exudyn_engine import inverse_dynamics

    dt = 1e-3
    duration = 0.1 if c.quick else c.traj.duration  # the whole paper-like trajectory

    last = {}

    def run():
        last["run"] = inverse_dynamics(c.robot, c.traj, dt, duration=duration)

    wall = median_time(run, repeat=1 if c.quick else 3, warmup=0)
    simulated = float(last["run"].t[-1])  # whole steps
    steps = round(simulated / dt)
    return [item(name, wall / simulated, "wall s / sim s", wall / steps / c.rnea,
                 "bare pin.rnea (wall time per step)", None, simulated_s=simulated, wall_s=wall)]


def erd_robots_dir() -> Path | None:
    import site

    for sp in [*site.getsitepackages(), site.getusersitepackages()]:
        d = Path(sp) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if d.is_dir():
            return d
    return None


ERD = {  # name: (urdf path below robots/, free flyer)
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False),
    "solo12": ("solo_description/robots/solo12.urdf", True),
    "talos": ("talos_data/robots/talos_reduced.urdf", True),
}


def load_erd(name: str) -> pin.Model:
    try:
        import example_robot_data as erd  # the loaders (example-robot-data-loaders)

        return erd.load(name).model
    except Exception:
        root = erd_robots_dir()
        if root is None:
            raise FileNotFoundError("example-robot-data robot files not found") from None
        path, ff = ERD[name]
        return pin.buildModelFromUrdf(str(root / path), pin.JointModelFreeFlyer()) if ff else \
            pin.buildModelFromUrdf(str(root / path))


def bench_context(c: Context) -> list[dict]:
    r0 = c.rnea
    out = [item("bare pin.rnea, PAMINSA tree", r0 * 1e6, "us", 1.0, "PAMINSA tree rnea", None,
                nv=c.robot.nv)]
    for name in ERD:
        try:
            m = load_erd(name)
        except Exception as exc:
            out.append({"name": f"bare pin.rnea, {name}", "skipped": str(exc)})
            continue
        d = m.createData()
        q = pin.neutral(m)
        rng = np.random.default_rng(0)
        v, a = rng.standard_normal(m.nv), rng.standard_normal(m.nv)
        t = micro(lambda m=m, d=d, q=q, v=v, a=a: pin.rnea(m, d, q, v, a), repeat=c.rep)
        out.append(item(f"bare pin.rnea, {name}", t * 1e6, "us", t / r0, "PAMINSA tree rnea", None, nv=m.nv))
    return out


# ----------------------------------------------------------- naive finite-difference baselines
def naive_static(robot, pose: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """τ = J_a^{-T} ∇_p V with ∇_p V by central differences of Pinocchio's potential energy."""
    from paminsa_pin.geometry import actuation_jacobian

    m, d = robot.model, robot.model.createData()
    grad = np.empty(4)
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        vp = pin.computePotentialEnergy(m, d, robot.configuration(pose + e))
        vm = pin.computePotentialEnergy(m, d, robot.configuration(pose - e))
        grad[j] = (vp - vm) / (2 * h)
    Ja = actuation_jacobian(robot.params, pose[None])[0]
    return np.linalg.solve(Ja.T, grad)


def _kinetic(robot, d, p, pd) -> float:
    q, v, _ = robot.state(p, pd)
    M = pin.crba(robot.model, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    return 0.5 * v @ M @ v


def _dL_dpd(robot, d, p, pd, h) -> np.ndarray:
    g = np.empty(4)
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        g[j] = (_kinetic(robot, d, p, pd + e) - _kinetic(robot, d, p, pd - e)) / (2 * h)
    return g


def naive_dynamics(robot, p, pd, pdd, h: float = 1e-5) -> np.ndarray:
    """τ = J_a^{-T} (d/dt ∂L/∂ṗ − ∂L/∂p) of the reduced Lagrangian L(p, ṗ) = T − V, all by
    central differences (d/dt along the motion: a directional difference in (p, ṗ))."""
    from paminsa_pin.geometry import actuation_jacobian

    m, d = robot.model, robot.model.createData()
    ddt = (_dL_dpd(robot, d, p + h * pd, pd + h * pdd, h) - _dL_dpd(robot, d, p - h * pd, pd - h * pdd, h)) / (2 * h)
    dLdp = np.empty(4)
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        lp = _kinetic(robot, d, p + e, pd) - pin.computePotentialEnergy(m, d, robot.configuration(p + e))
        lm = _kinetic(robot, d, p - e, pd) - pin.computePotentialEnergy(m, d, robot.configuration(p - e))
        dLdp[j] = (lp - lm) / (2 * h)
    Ja = actuation_jacobian(robot.params, p[None])[0]
    return np.linalg.solve(Ja.T, ddt - dLdp)


def bench_naive(c: Context) -> list[dict]:
    r, tr = c.robot, c.traj
    n = 5 if c.quick else 20
    poses = c.poses[:n]
    t_an = median_time(lambda: r.static_torques(poses), repeat=c.rep) / n
    t_fd = median_time(lambda: [naive_static(r, p) for p in poses], repeat=1 if c.quick else 3) / n
    err_s = float(np.max(np.abs(np.array([naive_static(r, p) for p in poses]) - r.static_torques(poses))))
    idx = np.linspace(0, len(tr) - 1, n + 2).astype(int)[1:-1]
    p, pd, pdd = tr.pose[idx], tr.pose_dot[idx], tr.pose_ddot[idx]
    t_an_d = median_time(lambda: r.inverse_dynamics(p, pd, pdd), repeat=c.rep) / n
    fd = lambda: np.array([naive_dynamics(r, *x) for x in zip(p, pd, pdd)])  # noqa: E731
    t_fd_d = median_time(fd, repeat=1, warmup=0) / n
    err_d = float(np.max(np.abs(fd() - r.inverse_dynamics(p, pd, pdd)))) if not c.quick else None
    return [
        item("naive statics: central differences of V (slowdown)", t_fd * 1e6, "us", t_fd / t_an,
             "analytic static_torques per pose", None, poses=n, max_abs_diff=err_s),
        item("naive dynamics: differences of the reduced Lagrangian (slowdown)", t_fd_d * 1e6, "us",
             t_fd_d / t_an_d, "analytic inverse_dynamics per sample", None, samples=n, max_abs_diff=err_d),
    ]


def bench_study(c: Context) -> list[dict]:
    """Design-study throughput: serial against the embedded LocalCluster of 2 worker processes.

    Both warm (the serial process and the workers have evaluated designs before); each repetition
    times the same fresh designs (a Sobol sample of k, l_B4 and the counterweight option, never
    seen before by either, so no cache hit) serially then on the cluster, and the medians are kept:
    the shared machine's parallel capacity varies from minute to minute. The cluster's start-up is
    an item of its own.
    """
    from paminsa_pin import study
    from paminsa_pin.study.runner import client_for

    space = study.DesignSpace(ranges={"k": (2.5, 4.0), "l_B4": (0.55, 0.70)},
                              choices={"balance": ["none", "joint7", "B3:0.05"]})
    # the shared machine's parallel capacity varies: several repetitions, each long enough that the
    # tail (one worker idle while the other ends its last design, half a design on average) is small
    n, reps = (24, 1) if c.quick else (96, 5)  # a design costs ~0.1 s: enough of them to dwarf the dispatch
    serial, cluster = [], []
    study.run(space.sample(4, seed=100), scheduler="serial", progress=False)
    t0 = time.perf_counter()
    with client_for(None, 2) as client:
        startup = time.perf_counter() - t0
        study.run(space.sample(4, seed=101), scheduler=client, progress=False)
        for option in ("none", "joint7", "B3:0.05"):  # every worker warm (imports, compiled kernels, the
            client.run(study.evaluate, {"k": 2.8, "balance": option})  # template of each topology)
        for rep in range(reps):
            designs = space.sample(n, seed=rep)
            for scheduler, times in (("serial", serial), (client, cluster)):
                t0 = time.perf_counter()
                study.run(designs, scheduler=scheduler, progress=False)
                times.append(time.perf_counter() - t0)
    ratios = [s / p for s, p in zip(serial, cluster)]
    ratio = statistics.median(ratios)
    per_design = statistics.median(serial) / n
    return [
        item("design study, serial", 1 / per_design, "designs/s", 1.0, "serial throughput", None, designs=n,
             repeats=reps),
        item("design study, embedded LocalCluster of 2 workers", n / statistics.median(cluster), "designs/s",
             ratio, "serial throughput", ">= 1.7", designs=n, repeats=reps, ratios=ratios),
        item("design study, seconds per design (serial)", per_design, "s", per_design / c.rnea, "bare pin.rnea",
             None),
        item("design study, embedded cluster start-up (2 workers)", startup, "s", startup / per_design,
             "seconds per design (serial)", None),
    ]


def bench_design(c: Context) -> list[dict]:
    """One ``study.evaluate`` (every metric, cycle time, shaking and GCI included) in bare rnea.

    Fresh designs each repetition (a random sample of k, l_B4 and the balancing option; the
    templates of the three topologies warm), serial, in this process; the baseline is measured
    before and after each repetition and averaged (the shared machine's speed drifts). The
    xacro route (``fast=False``: the xacro expanded per design, the numpy radius search) is a
    context item, on fewer designs.
    """
    from paminsa_pin import study

    space = study.DesignSpace(ranges={"k": (2.5, 4.0), "l_B4": (0.55, 0.70)},
                              choices={"balance": ["none", "joint7", "B3:0.05"]})
    for design in space.sample(6, method="random", seed=999):  # templates, compiled kernels, toppra warm
        study.evaluate(design)
    n, reps = (4, 3) if c.quick else (12, 5)

    def per_design(fast: bool, count: int, seed: int) -> float:
        designs = space.sample(count, method="random", seed=seed)
        base = c.rnea
        t0 = time.perf_counter()
        for design in designs:
            study.evaluate(design, fast=fast)
        t = (time.perf_counter() - t0) / count
        return t / ((base + c.rnea) / 2), t

    fast = [per_design(True, n, rep) for rep in range(reps)]
    xacro = [per_design(False, 2, 100 + rep) for rep in range(2 if c.quick else 3)]
    ratio, seconds = statistics.median(r for r, _ in fast), statistics.median(t for _, t in fast)
    xratio, xseconds = statistics.median(r for r, _ in xacro), statistics.median(t for _, t in xacro)
    return [
        item("study.evaluate, one design (fast path: template model, refined radius)", seconds, "s", ratio,
             "bare pin.rnea", "<= 1e4", designs=n, repeats=reps, ratios=[r for r, _ in fast]),
        item("study.evaluate, one design (xacro route, vectorized radius)", xseconds, "s", xratio, "bare pin.rnea",
             None, speedup=xratio / ratio),
    ]


def _paminsa_command() -> list[str]:
    """The installed console script next to this interpreter, else its launcher module."""
    exe = Path(sys.executable).with_name("paminsa")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "paminsa_pin"]


def bench_startup(c: Context) -> list[dict]:
    """Start-up of whole ``paminsa`` processes against ``python -c "import pinocchio, numpy"``.

    Paired runs: each repetition runs the baseline and the three commands one after the other,
    in alternating order (forward, then backward), and each command's ratio is taken against the
    baseline of its own repetition; the median of the ratios is the figure, their spread is in
    the extras. One warm-up round first (page cache, the kernels' compiled cache).
    """
    base = [sys.executable, "-c", "import pinocchio, numpy"]
    cmd = _paminsa_command()
    rows = [("`paminsa --version`", [*cmd, "--version"], "<= 1.3"),
            ("`paminsa --help`", [*cmd, "--help"], "<= 1.3"),
            ("`paminsa statics 0.05 -0.03 60deg -0.3` (one pose)", [*cmd, "statics", "0.05", "-0.03", "60deg", "-0.3"],
             "<= 3")]

    def wall(args) -> float:
        t0 = time.perf_counter()
        p = subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        dt = time.perf_counter() - t0
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} failed ({p.returncode}): {p.stderr[-300:]}")
        return dt

    for args in [base, *(r[1] for r in rows)]:
        wall(args)
    reps = 9
    baselines, times = [], {name: [] for name, _, _ in rows}
    for rep in range(reps):
        order = [None, *range(len(rows))]
        for k in order if rep % 2 == 0 else order[::-1]:
            if k is None:
                baselines.append(wall(base))
            else:
                times[rows[k][0]].append(wall(rows[k][1]))
    out = []
    for name, _, target in rows:
        ratios = [t / b for t, b in zip(times[name], baselines)]
        out.append(item(f"start-up: {name}", statistics.median(times[name]), "s", statistics.median(ratios),
                        '`python -c "import pinocchio, numpy"` (paired runs)', target, repeats=reps,
                        ratio_min=min(ratios), ratio_max=max(ratios), baseline_s=statistics.median(baselines)))
    return out


def bench_compilation(c: Context) -> list[dict]:
    """The kernels' compilation: a process making the first calls of every compiled function
    (``first_calls.py``) on an empty numba cache (it compiles them all) against the same process
    on the cache it wrote (it loads them). Two repetitions, each on its own empty cache; the
    median of the per-repetition ratios."""
    script = [sys.executable, str(Path(__file__).with_name("first_calls.py"))]

    def wall(cache: str) -> float:
        t0 = time.perf_counter()
        p = subprocess.run(script, capture_output=True, text=True, env={**os.environ, "NUMBA_CACHE_DIR": cache})
        if p.returncode != 0:
            raise RuntimeError(f"first_calls.py failed ({p.returncode}): {p.stderr[-300:]}")
        return time.perf_counter() - t0

    cold, warm, files = [], [], 0
    for _ in range(2):
        with tempfile.TemporaryDirectory() as cache:
            cold.append(wall(cache))
            warm.append(wall(cache))
            files = sum(1 for _ in Path(cache).rglob("*.nbc"))
    ratios = [a / b for a, b in zip(cold, warm)]
    return [item("first calls of every kernel on an empty numba cache (compiles them all)", statistics.median(cold),
                 "s", statistics.median(ratios), "the same process on the cache it wrote", None, repeats=2,
                 warm_s=statistics.median(warm), cached_functions=files)]


def bench_optimize(c: Context) -> list[dict]:
    """study.optimize: the optimiser's own time per generation against the generation's evaluation,
    and 2 workers against 1 (the same optimisation, NSGA-II over k, l_B4 and the counterweight
    option, every generation a barrier, on two embedded clusters started side by side).

    Both clusters warm, through the path an optimisation takes (a study's tasks, then every
    topology's template on every worker); each repetition runs a fresh optimisation (its own seed:
    no design seen before) on 1 worker, then the same on 2 (5 repetitions), and the median of the per-repetition
    ratios is kept: the shared machine's parallel capacity varies from minute to minute.
    """
    from paminsa_pin import study
    from paminsa_pin.study.runner import client_for

    space = study.DesignSpace(ranges={"k": (2.5, 4.0), "l_B4": (0.55, 0.70)},
                              choices={"balance": ["none", "joint7", "B3:0.05"]})
    population, generations, reps = (6, 2, 1) if c.quick else (64, 3, 5)  # the default population
    args = {"constraints": {"max_static_torque": ("<=", 1e-6)}, "population": population,
            "generations": generations, "progress": False}
    objectives = ["peak_dynamic_torque", "moving_mass"]
    serial = study.optimize(space, objectives, scheduler="serial", seed=1, **args)
    hist = serial.history
    overhead = [o / e for o, e in zip(hist["optimizer_s"], hist["evaluation_s"]) if e > 0]
    times: dict[int, list[float]] = {1: [], 2: []}
    with client_for(None, 1) as one, client_for(None, 2) as two:
        clients = {1: one, 2: two}
        for client in clients.values():
            study.run(space.sample(4, seed=100), scheduler=client, progress=False)
            for balance in ("none", "joint7", "B3:0.05"):  # every worker warm: imports, kernels, templates
                client.run(study.evaluate, {"k": 2.8, "balance": balance})
        for rep in range(reps):
            for workers, client in clients.items():
                t0 = time.perf_counter()
                result = study.optimize(space, objectives, scheduler=client, seed=2 + rep, **args)
                times[workers].append(time.perf_counter() - t0)
    ratios = [a / b for a, b in zip(times[1], times[2])]
    n = len(result.table)
    return [
        item("optimisation: optimiser overhead per generation / its evaluation", statistics.median(hist["optimizer_s"]),
             "s", statistics.median(overhead), "evaluation time of the generation (serial)", "<= 0.05",
             population=population, generations=generations),
        item("optimisation, embedded LocalCluster: 2 workers / 1", n / statistics.median(times[2]), "designs/s",
             statistics.median(ratios), "1 worker", ">= 1.7", designs=n, population=population,
             generations=generations, repeats=reps, ratios=ratios),
    ]


def bench_memory(c: Context) -> list[dict]:
    cmd = _paminsa_command()
    with tempfile.TemporaryDirectory() as tmp:
        args = [*cmd, "report", "--out", str(Path(tmp) / "report")]
        t0 = time.perf_counter()
        if shutil.which("time") or Path("/usr/bin/time").exists():
            p = subprocess.run(["/usr/bin/time", "-v", *args], capture_output=True, text=True)
            line = [x for x in p.stderr.splitlines() if "Maximum resident set size" in x]
            kb = float(line[-1].split(":")[1]) if line else float("nan")
            how = "/usr/bin/time -v"
        else:
            p = subprocess.run(args, capture_output=True, text=True)
            kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
            how = "getrusage(RUSAGE_CHILDREN)"
        wall = time.perf_counter() - t0
    extra = {"how": how, "wall_s": wall, "exit_code": p.returncode}
    if p.returncode != 0:  # report the peak up to the failure, and the failure
        err = [x for x in p.stderr.splitlines() if "Error" in x and not x.startswith(("\t", " "))]
        extra["error"] = (err[-1] if err else p.stderr[-300:]).strip()
    if not np.isfinite(kb):
        return [{"name": "peak memory of paminsa report", "skipped": extra.get("error", "no RSS reading")}]
    mb = kb / 1024
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return [item("peak memory of `paminsa report`", mb, "MB", mb / base, "peak RSS of this benchmark process",
                 None, **extra)]


def bench_cycle(c: Context) -> list[dict]:
    """The Adept cycle timed under the default limits: TOPP-RA's solve with its coefficients and
    its check (the whole pp.cycle.adept_cycle_time), and the scaled law as context."""
    from paminsa_pin.cycle import adept_cycle_time
    from paminsa_pin.limits import ActuatorLimits

    r, lim = c.robot, ActuatorLimits.default()
    res = adept_cycle_time(r, lim)
    t = median_time(lambda: adept_cycle_time(r, lim), repeat=c.rep)
    ts = median_time(lambda: adept_cycle_time(r, lim, method="scaled"), repeat=c.rep)
    grid = int(res.there.grid.size)
    return [item("Adept cycle, time-optimal solve (TOPP-RA, checked)", t * 1e3, "ms", t / c.rnea, "bare pin.rnea",
                 "<= 3000", grid_points=grid, cycle_s=res.duration, margin=res.there.margin),
            item("Adept cycle, scaled quintic law", ts * 1e3, "ms", ts / c.rnea, "bare pin.rnea", None,
                 cycle_s=adept_cycle_time(r, lim, method="scaled").duration)]


ITEMS = [
    ("inverse_dynamics", bench_inverse_dynamics),
    ("cycle", bench_cycle),
    ("base_wrench", bench_base_wrench),
    ("statics", bench_statics),
    ("paper_model", bench_paper),
    ("inverse_geometry", bench_inverse_geometry),
    ("simulation", bench_simulation),
    ("exudyn", bench_exudyn),
    ("context", bench_context),
    ("naive", bench_naive),
    ("study", bench_study),
    ("design", bench_design),
    ("optimize", bench_optimize),
    ("memory", bench_memory),
    ("startup", bench_startup),
    ("compilation", bench_compilation),
]


def run(quick: bool = False, skip=(), log=print) -> dict:
    t0 = time.perf_counter()
    c = Context(quick)
    items = []
    for key, fn in ITEMS:
        if key in skip or (quick and key in ("memory", "startup", "compilation")):  # whole processes: full runs
            continue
        t1 = time.perf_counter()
        new = fn(c)
        for it in new:
            it["group"] = key
        items += new
        log(f"  {key}: {time.perf_counter() - t1:.1f} s")
    return {
        "machine": machine(),
        "quick": quick,
        "baselines": {  # medians of the baselines measured next to the items that ran
            f"{name}_us": statistics.median(c.measured[key]) * 1e6 if c.measured[key] else None
            for name, key in (("rnea", "rnea"), ("generalized_gravity", "gravity"))
        } | {
            f"{name}_us_all": [x * 1e6 for x in c.measured[key]]
            for name, key in (("rnea", "rnea"), ("generalized_gravity", "gravity"))
        },
        "items": items,
        "wall_s": time.perf_counter() - t0,
    }


def _fmt(x) -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "**no**"
    if isinstance(x, float):
        return f"{x:.3g}" if abs(x) < 1e5 else f"{x:.3e}"
    return str(x)


def markdown(res: dict) -> str:
    m = res["machine"]
    lines = [
        "# paminsa_pin benchmarks",
        "",
        f"{m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, numpy {m['numpy']}, "
        f"pinocchio {m['pinocchio']}; {m['date']}{' (quick mode)' if res['quick'] else ''}.",
        "Baselines: " + ", ".join(
            f"{label} {b:.2f} µs" for label, b in (("bare `pin.rnea`", res["baselines"]["rnea_us"]),
                                                   ("`computeGeneralizedGravity`",
                                                    res["baselines"]["generalized_gravity_us"]))
            if b is not None) + " (medians).",
        "",
        "| item | value | unit | ratio | ratio of | target | met |",
        "|---|---|---|---|---|---|---|",
    ]
    for it in res["items"]:
        if "skipped" in it:
            lines.append(f"| {it['name']} | skipped | | | {it['skipped'][:60]} | | |")
            continue
        if it.get("exit_code"):
            it = {**it, "name": f"{it['name']} (report failed, exit {it['exit_code']}: {it.get('error', '')[:70]})"}
        tgt = "–" if it["target"] is None else f"{'ratio' if it['target_on'] == 'ratio' else 'value'} {it['target']}"
        lines.append(f"| {it['name']} | {_fmt(it['value'])} | {it['unit']} | {_fmt(it['ratio'])} | {it['ratio_of']} "
                     f"| {tgt} | {_fmt(it['met'])} |")
    lines.append("")
    return "\n".join(lines)
