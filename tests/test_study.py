"""Design studies (paminsa_pin.study): sampling, the metrics, and runs on real Dask clusters.

Every cluster here is real and local (127.0.0.1): an embedded LocalCluster of 2 worker
processes, one started by a fixture (whose worker is killed mid-study), and a `dask scheduler` +
two `dask worker` subprocesses driven by `paminsa study`. Every process started is stopped by
its pid. Design counts and the pose sample are kept small; runs are shared in module fixtures.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import psutil
import pytest
from conftest import child_pids, kill_a_busy_worker
from distributed.diagnostics.plugin import SchedulerPlugin

import paminsa_pin as pp
from paminsa_pin import study
from paminsa_pin.exceptions import ParameterError
from paminsa_pin.geometry import REGULAR_REGION, regular_mask
from paminsa_pin.study import runner
from paminsa_pin.study.boundary import singularity_free_radius
from paminsa_pin.study.config import load_study
from paminsa_pin.study.design import resolve
from paminsa_pin.study.metrics import TRAJECTORY_RATE
from paminsa_pin.study.store import read_metadata
from paminsa_pin.study.summary import pareto_front, write_summary

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
POSES = study.PoseSample(200, 3)
STUDY_TOML = """base = "paper"
[ranges]
k = [2.5, 4.0]
[choices]
balance = ["none", "joint7", "B3:0.05"]
[sampling]
method = "grid"
n = 2
[poses]
n = 200
seed = 3
"""
INVALID = {"k": 0.9, "balance": "none"}  # k ≤ 1: the parameter set refuses it
UNASSEMBLABLE = {"l_B3": 0.2, "l_B4": 0.2, "balance": "none"}  # |P8P5| at H0 > l_B4 + l_B8 = 0.4 m


def same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Bit for bit equal, but for evaluation_s (wall time)."""
    pd.testing.assert_frame_equal(a.drop(columns="evaluation_s"), b.drop(columns="evaluation_s"), check_exact=True)


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("study") / "STUDY.toml"
    path.write_text(STUDY_TOML)
    return path


@pytest.fixture(scope="module")
def designs(study_file) -> study.Designs:
    """The TOML's 6 designs, then an invalid one and one that cannot assemble at H0."""
    grid = load_study(study_file).designs
    return study.Designs([*grid, INVALID, UNASSEMBLABLE], grid.base)


@pytest.fixture(scope="module")
def serial(designs) -> pd.DataFrame:
    return study.run(designs, scheduler="serial", poses=POSES, progress=False)


@pytest.fixture(scope="module")
def client():
    """The embedded cluster run() starts (2 single-threaded worker processes) and its client.

    Everything it listens on is on 127.0.0.1.
    """
    with runner.client_for(None, 2) as c:
        c.wait_for_workers(2, timeout=60)
        processes = [psutil.Process(), *psutil.Process().children(recursive=True)]
        listening = {conn.laddr.ip for p in processes for conn in p.net_connections(kind="inet")
                     if conn.status == psutil.CONN_LISTEN}
        assert listening == {"127.0.0.1"}
        yield c


# ---------------------------------------------------------------------------- sampling
SPACE = study.DesignSpace(ranges={"k": (2.5, 4.0), "l_B4": (0.55, 0.70)},
                          choices={"balance": ["none", "joint7", "B3:0.05"]})


@pytest.mark.parametrize("method", ["sobol", "lhs", "random"])
def test_sampling_sizes_bounds_and_seeds(method):
    a = SPACE.sample(64, method=method, seed=0)
    assert len(a) == 64 and a.base == pp.PaminsaParameters.paper()
    assert all(set(d) == {"k", "l_B4", "balance"} for d in a)
    k, l4 = np.array([d["k"] for d in a]), np.array([d["l_B4"] for d in a])
    assert k.min() >= 2.5 and k.max() < 4.0 and l4.min() >= 0.55 and l4.max() < 0.70
    assert k.max() - k.min() > 1.2  # spread over the range, not clumped
    assert {d["balance"] for d in a} == {"none", "joint7", "B3:0.05"}
    assert SPACE.sample(64, method=method, seed=0) == a  # reproducible by seed
    assert SPACE.sample(64, method=method, seed=1) != a
    heavy = study.DesignSpace(ranges={"k": (2.5, 4.0)}, base=pp.PaminsaParameters.paper().replace(m_pl=3.0))
    assert heavy.sample(8, method=method)[2:5].base.m_pl == 3.0  # a slice keeps the base


def test_lhs_stratifies_and_sobol_balances():
    n = 32
    for name, (lo, hi) in SPACE.ranges.items():
        x = np.array([d[name] for d in SPACE.sample(n, method="lhs", seed=4)])
        assert sorted(np.floor((x - lo) / (hi - lo) * n).astype(int)) == list(range(n))  # one per stratum
        x = np.array([d[name] for d in SPACE.sample(n, method="sobol", seed=4)])
        assert np.histogram(x, bins=4, range=(lo, hi))[0].tolist() == [8, 8, 8, 8]  # base-2 balance


def test_grid():
    g = SPACE.grid({"k": 3, "l_B4": 2})
    assert len(g) == 3 * 2 * 3
    assert g[0] == {"k": 2.5, "l_B4": 0.55, "balance": "none"}
    assert g[1] == {"k": 2.5, "l_B4": 0.55, "balance": "joint7"}
    assert g[-1] == {"k": 4.0, "l_B4": 0.70, "balance": "B3:0.05"}
    assert sorted({d["k"] for d in g}) == [2.5, 3.25, 4.0]
    assert len(SPACE.grid(2)) == 12
    with pytest.raises(ValueError, match="count for each range"):
        SPACE.grid({"k": 3})


def test_study_file_with_a_base_file(tmp_path):
    base = pp.PaminsaParameters.paper().replace(m_pl=3.0)
    (tmp_path / "params").mkdir()
    base.to_toml(tmp_path / "params" / "heavy.toml")
    path = tmp_path / "STUDY.toml"
    path.write_text('base = "params/heavy.toml"\n[choices]\nk = [2.5, 3.5]\n'
                    '[sampling]\nmethod = "random"\nn = 5\nseed = 2\n[poses]\nn = 50\n')
    spec = load_study(path)
    assert spec.designs.base == base and spec.poses == study.PoseSample(50, 0)
    assert [d["k"] for d in spec.designs] == [d["k"] for d in spec.space.sample(5, method="random", seed=2)]
    assert {d["k"] for d in spec.designs} <= {2.5, 3.5}
    path.write_text('[ranges]\nk = [2.5, 3.5]\n[sampling]\nmethod = "halton"\nn = 4\n')
    with pytest.raises(ParameterError, match=r"STUDY\.toml: method must be one of"):
        load_study(path)


def test_bad_spaces_and_designs_are_refused():
    with pytest.raises(ParameterError, match=r"l_B7 is derived \(l_B7 = l_B4/k"):
        study.DesignSpace(ranges={"l_B7": (0.1, 0.3)})
    with pytest.raises(ParameterError, match="l_B8 is derived"):
        study.evaluate({"l_B8": 0.4})
    with pytest.raises(ParameterError, match="unknown design variable 'kk'"):
        study.DesignSpace(ranges={"kk": (1, 2)})
    with pytest.raises(ParameterError, match="low < high"):
        study.DesignSpace(ranges={"k": (3.0, 2.0)})
    with pytest.raises(ParameterError, match="'B3:<d>' needs a distance d > 0 m"):
        study.DesignSpace(choices={"balance": ["B3:-0.1"]})
    with pytest.raises(ParameterError, match="balance option must be"):
        study.run([{"balance": "B5:0.1"}], scheduler="serial", progress=False)
    with pytest.raises(ParameterError, match="must be a number"):
        study.evaluate({"k": "3"})
    with pytest.raises(ValueError, match="scheduler must be None, 'serial', an address"):
        study.run([{"k": 3.1}], scheduler="local", progress=False)


# ---------------------------------------------------------------------------- metrics
def test_paper_reference_values():
    row = study.evaluate({})
    assert row["status"] == "ok" and row["error"] == ""
    assert round(row["balancing_mass_joint7"], 3) == 2.783
    assert round(row["static_force_H0"], 3) == 219.970
    assert row["workspace_coverage"] == 1.0
    robot = pp.Paminsa(pp.PaminsaParameters.paper())
    assert row["moving_mass"] == robot.total_mass
    traj = pp.trajectory.paper_like(robot.params, rate=TRAJECTORY_RATE)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert row["peak_dynamic_torque"] == np.abs(tau[:, :3]).max()
    rms = max(np.sqrt(np.trapezoid(tau[:, j] ** 2, traj.t) / traj.t[-1]) for j in range(3))
    assert row["rms_dynamic_torque"] == pytest.approx(rms, rel=1e-14)  # summation order only
    assert row["peak_dynamic_force"] == np.abs(tau[:, 3]).max()
    lo, hi = np.array(REGULAR_REGION).T
    poses = lo + (hi - lo) * np.random.default_rng(0).random((1000, 4))  # the default sample, all covered
    tau_s = robot.static_torques(poses)
    assert row["max_static_torque"] == np.abs(tau_s[:, :3]).max()
    assert (row["m4_static_force_min"], row["m4_static_force_max"]) == (tau_s[:, 3].min(), tau_s[:, 3].max())
    assert row["design_id"] == hashlib.sha256(robot.params.to_toml_string().encode()).hexdigest()[:16]
    assert study.evaluate({"k": 3.0})["design_id"] == row["design_id"]  # the same parameter set
    # the new metrics: the shaking wrench along the same trajectory, the GCI over the covered poses,
    # the Adept cycle timed on the study's grid
    w = robot.shaking_wrench(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert row["peak_shaking_force"] == np.linalg.norm(w[:, :3], axis=1).max()
    assert row["peak_shaking_moment"] == np.linalg.norm(w[:, 3:], axis=1).max()
    assert row["gci"] == np.mean(pp.dexterity.inverse_condition(robot, poses))
    assert 0 < row["gci"] < 1
    cycle = pp.cycle.adept_cycle_time(robot, pp.ActuatorLimits.default(), intervals=32)
    assert row["cycle_time"] == cycle.duration and row["picks_per_minute"] == 60 / cycle.duration
    assert row["cycle_time"] == pytest.approx(pp.cycle.adept_cycle_time(robot).duration, rel=0.01)  # 64 intervals


def test_trajectory_metrics_at_250_hz_are_those_at_1_khz():
    """The study samples the paper-like trajectory at 250 Hz: its dynamic and shaking peaks and
    the RMS over time (trapezoidal rule) move by less than 1e-4 relative against the 1 kHz
    default (three designs, balanced or not); the plain mean of the 1 kHz samples, the earlier
    definition of the RMS, is within 0.2 % of it (its end samples weigh 1/N too much)."""
    for design in ({}, {"balance": "joint7"}, {"k": 2.6, "l_B4": 0.58}):
        params = resolve(design, pp.PaminsaParameters.paper())
        robot = pp.Paminsa(params)
        traj = pp.trajectory.paper_like(params)
        assert traj.t[1] == pytest.approx(1e-3)
        tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
        w = robot.shaking_wrench(traj.pose, traj.pose_dot, traj.pose_ddot)
        full = {"peak_dynamic_torque": np.abs(tau[:, :3]).max(),
                "rms_dynamic_torque": np.sqrt(np.trapezoid(tau[:, :3] ** 2, traj.t, axis=0) / traj.t[-1]).max(),
                "peak_dynamic_force": np.abs(tau[:, 3]).max(),
                "peak_shaking_force": np.linalg.norm(w[:, :3], axis=1).max(),
                "peak_shaking_moment": np.linalg.norm(w[:, 3:], axis=1).max()}
        row = study.evaluate(design)
        for name, value in full.items():
            assert row[name] == pytest.approx(value, rel=1e-4), name
        sample_mean = np.sqrt(np.mean(tau[:, :3] ** 2, axis=0)).max()
        assert row["rms_dynamic_torque"] == pytest.approx(sample_mean, rel=2e-3)


def test_balanced_design_cancels_the_static_torques():
    row = study.evaluate({"balance": "joint7"})
    assert row["max_static_torque"] < 1e-9
    assert row["moving_mass"] == pytest.approx(pp.Paminsa().total_mass + 3 * 2.783, abs=1e-12)
    assert row["m4_static_force_max"] - row["m4_static_force_min"] < 1e-9
    assert row["balancing_mass_joint7"] == pytest.approx(2.783, abs=1e-12)  # of the unbalanced machine
    assert row["peak_dynamic_torque"] < study.evaluate({})["peak_dynamic_torque"]


def test_unbalanceable_design():
    """A heavy joint 7 (m7 = 5 kg) makes M_p2 < 0: the joint-7 mass is negative, balancing fails."""
    from paminsa_pin.paper.coefficients import base_coefficients

    mp2 = base_coefficients(pp.PaminsaParameters.paper().replace(m7=5.0))["M_p2"]
    assert mp2 < 0
    row = study.evaluate({"m7": 5.0})
    assert row["status"] == "ok" and row["balancing_mass_joint7"] == pytest.approx(3.0 * mp2 / 9.81, rel=1e-14)
    row = study.evaluate({"m7": 5.0, "balance": "joint7"})
    assert row["status"] == "failed"
    assert row["error"].startswith("ParameterError: cannot balance with option 'joint7': M_p2 = ")


def test_singularity_free_radius_is_the_fig3_boundary():
    params = pp.PaminsaParameters.paper()
    r = singularity_free_radius(params, 1e4)
    tmap = pp.static_torque_map(np.pi / 3, -0.3, resolution=401, params=params, progress=False)
    X, Y = np.meshgrid(tmap.x, tmap.y)
    h = tmap.x[1] - tmap.x[0]
    assert abs(np.hypot(X, Y)[~tmap.valid].min() - r) < h  # the nearest invalid grid pose
    phi = np.linspace(0, 2 * np.pi, 7200, endpoint=False)
    for radius, inside in ((r * (1 - 1e-6), True), (r + 1e-6, False)):
        poses = np.column_stack([radius * np.cos(phi), radius * np.sin(phi), np.full(phi.size, np.pi / 3),
                                 np.full(phi.size, -0.3)])
        ok = regular_mask(params, poses, 1e4, working_mode="nominal")
        assert ok.all() if inside else not ok.all()


def test_invalid_and_unassemblable_rows(serial):
    by_status = serial.set_index("design_id")
    invalid = serial[serial["k"] == 0.9].iloc[0]
    assert invalid["status"] == "invalid"
    assert invalid["error"] == "magnification k must be > 1, got k = 0.9"
    failed = serial[serial["l_B4"] == 0.2].iloc[0]
    assert failed["status"] == "failed"
    assert failed["error"].startswith("WorkspaceError: pose outside the workspace")
    assert "leg 1 cannot assemble, |P8P5| = 0.463553 m" in failed["error"]
    for row in (invalid, failed):
        assert all(row[m] is pd.NA for m in study.METRICS if m != "evaluation_s")
    assert (serial["status"] == "ok").sum() == 6 and len(by_status) == 8
    assert set(serial.loc[serial["status"] == "ok", "l_B4"]) == {0.63}  # filled with the base's value


# ---------------------------------------------------------------------------- schedulers
def test_embedded_cluster_equals_serial_bit_for_bit(designs, serial):
    before = child_pids()
    table = study.run(designs, scheduler=None, workers=2, poses=POSES, progress=False)
    same(table, serial)
    assert list(table["design_id"]) == list(serial["design_id"])  # input order
    assert table.attrs["evaluated"] == 8
    deadline = time.monotonic() + 10
    while child_pids() - before and time.monotonic() < deadline:  # the cluster is shut down afterwards
        time.sleep(0.2)
    assert not child_pids() - before


def _worker_settings(dask_worker=None):
    import dask

    return (os.environ.get("MALLOC_TRIM_THRESHOLD_"), os.environ.get("OMP_NUM_THREADS"),
            {key: dask.config.get(f"distributed.{key}") for key in runner.EMBEDDED_SETTINGS},
            {name: pc.callback_time for name, pc in dask_worker.periodic_callbacks.items()})


def _check_embedded(settings: dict) -> None:
    assert len(settings) == 2
    for trim, omp, config, callbacks in settings.values():
        assert trim == os.environ.get("MALLOC_TRIM_THRESHOLD_")  # as this process: glibc's default here
        assert omp == "1"  # Dask's other pre-spawn settings are kept
        assert config == runner.EMBEDDED_SETTINGS
        assert not any(name.startswith("profile") for name in callbacks)
        assert callbacks["tick"] == 1000 and callbacks["monitor"] == 5000  # ms
        assert "heartbeat" in callbacks


def test_embedded_cluster_settings(client):
    """Dask's memory trimming, stack profiler and 20-ms ticks are off in the embedded cluster only."""
    import dask

    _check_embedded(client.run(_worker_settings))
    servers = [client.cluster.scheduler, *client.cluster.workers.values()]  # in this process: the nannies
    assert all(server.periodic_callbacks["tick"].callback_time == 1000 for server in servers)
    nanny_memory = [nanny.periodic_callbacks["memory_monitor"].callback_time for nanny in servers[1:]]
    assert nanny_memory == [1000, 1000]
    assert dask.config.get("distributed.admin.tick.interval") == "20ms"  # the caller's configuration untouched
    assert dask.config.get("distributed.worker.profile.enabled") is True
    assert "MALLOC_TRIM_THRESHOLD_" in dask.config.get("distributed.nanny.pre-spawn-environ")


def _imported(prefixes: tuple[str, ...]) -> list[str]:
    return sorted(name for name in sys.modules if name.split(".")[0] in prefixes)


# pickled by value (cloudpickle does so for __main__'s functions): by reference, the worker would
# import this test module, and pandas with it
_imported.__module__ = "__main__"


def test_a_worker_imports_the_evaluation_only(designs, serial):
    """A study task unpickles into paminsa_pin.study.metrics: the runner's pandas (0.6 s of a
    worker's first task), the store and the optimiser stay out of the workers (a fresh cluster:
    the module's own runs functions of this test module, which imports pandas, on its workers)."""
    with runner.client_for(None, 1) as client:
        same(study.run(designs, scheduler=client, poses=POSES, progress=False), serial)
        for modules in client.run(_imported, ("pandas", "pyarrow", "pymoo")).values():
            assert modules == []
        for modules in client.run(_imported, ("paminsa_pin",)).values():
            assert "paminsa_pin.study.metrics" in modules
            assert not {"paminsa_pin.study.runner", "paminsa_pin.study.store"} & set(modules)


class PeakProcessing(SchedulerPlugin):
    """Scheduler plugin: the largest number of study tasks processing at once."""

    name = "peak-processing"

    def __init__(self):
        self.processing: set = set()
        self.peak = 0

    def transition(self, key, start, finish, *args, **kwargs):
        if str(key).startswith("evaluate_chunk"):
            (self.processing.add if finish == "processing" else self.processing.discard)(key)
            self.peak = max(self.peak, len(self.processing))


def test_killed_worker_every_row_once(client, designs, serial):
    peak = PeakProcessing()
    client.cluster.scheduler.add_plugin(peak)  # the LocalCluster's scheduler runs in this process
    table = kill_a_busy_worker(client, lambda: study.run(designs, scheduler=client, poses=POSES, progress=False,
                                                         chunk_size=1, max_in_flight=4))
    assert table["design_id"].is_unique and len(table) == len(designs)
    same(table, serial)
    _check_embedded(client.run(_worker_settings))  # the nanny's new process has the embedded settings
    assert 2 <= peak.peak <= 4  # 8 tasks of one design, at most max_in_flight = 4 submitted at once


KILLER_K = 3.1415  # the design whose evaluation ends its worker process
EVALUATE_CHUNK = runner.evaluate_chunk


def _killing_chunk(chunk, *args):
    """The workers' task in the next test: exits its process when its chunk holds k = KILLER_K."""
    if any(d.get("k") == KILLER_K for d in chunk):
        os._exit(1)
    return EVALUATE_CHUNK(chunk, *args)


def test_design_that_kills_its_worker_gets_a_failed_row(designs, serial, monkeypatch):
    import dask

    monkeypatch.setattr(runner, "evaluate_chunk", _killing_chunk)  # pickled by reference: workers import it
    work = [designs[0], {"k": KILLER_K, "balance": "none"}, designs[1], designs[2]]
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), runner.client_for(None, 2) as c:
        # one task in flight: the worker that dies holds the killing chunk only
        table = study.run(work, scheduler=c, poses=POSES, progress=False, chunk_size=2, max_in_flight=1)
    killed = table.iloc[1]
    assert killed["status"] == "failed" and killed["k"] == KILLER_K
    assert killed["error"].startswith("KilledWorker: the design's evaluation ended its worker process repeatedly")
    assert all(killed[m] is pd.NA for m in study.METRICS)
    same(table.drop(index=1).reset_index(drop=True), serial.iloc[:3].drop(columns=["l_B3", "l_B4"]))


def test_resume_after_kill_evaluates_only_the_missing(designs, serial, tmp_path, monkeypatch):
    out = tmp_path / "results.parquet"
    spec = tmp_path / "designs.json"
    spec.write_text(json.dumps(list(designs)))
    code = (f"import json; from paminsa_pin import study; study.run(json.load(open({str(spec)!r})), "
            f"scheduler='serial', out={str(out)!r}, poses=study.PoseSample(200, 3), progress=False, "
            f"checkpoint_s=0)")
    proc = subprocess.Popen([sys.executable, "-c", code], env=ENV)
    parts = out.with_name(out.name + ".parts")
    try:
        deadline = time.monotonic() + 120
        while len(list(parts.glob("part-*.parquet"))) < 3 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        proc.kill()  # mid-study, possibly mid-write
        proc.wait()
    assert not out.exists()
    done = {i for p in parts.glob("part-*.parquet") for i in pd.read_parquet(p)["design_id"]}
    assert 3 <= len(done) < len(designs)
    stale = tmp_path / ".results.parquet.0123.tmp"  # as a consolidation killed mid-write leaves it
    stale.write_bytes(b"PAR1")
    calls: list[int] = []
    evaluate_chunk = runner.evaluate_chunk

    def counted(chunk, *args):
        calls.append(len(chunk))
        return evaluate_chunk(chunk, *args)

    monkeypatch.setattr(runner, "evaluate_chunk", counted)
    table = study.run(designs, scheduler="serial", out=out, poses=POSES, progress=False)
    assert sum(calls) == table.attrs["evaluated"] == len(designs) - len(done)
    same(table, serial)
    assert not parts.exists() and not stale.exists()
    same(pd.read_parquet(out), serial)
    assert read_metadata(out) == POSES.metadata()
    calls.clear()
    assert study.run(designs, scheduler="serial", out=out, poses=POSES, progress=False).attrs["evaluated"] == 0
    assert calls == []
    with pytest.raises(ValueError, match="computed with the pose sample"):
        study.run(designs, scheduler="serial", out=out, poses=study.PoseSample(100, 3), progress=False)


def test_cli_on_a_dask_scheduler_and_two_workers(study_file, serial, tmp_path):
    from dask.distributed import Client

    sched_file = tmp_path / "scheduler.json"
    started = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                 "--no-dashboard", "--dashboard-address", "127.0.0.1:0", "--scheduler-file",
                                 str(sched_file)], env=ENV,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        worker = [str(BIN / "dask"), "worker", address, "--nthreads", "1", "--no-nanny", "--host", "127.0.0.1",
                  "--no-dashboard", "--dashboard-address", "127.0.0.1:0"]
        started += [subprocess.Popen(worker, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    for _ in range(2)]
        with Client(address) as c:
            c.wait_for_workers(2, timeout=60)
        listening = {conn.laddr.ip for proc in started for conn in psutil.Process(proc.pid).net_connections("inet")
                     if conn.status == psutil.CONN_LISTEN}
        assert listening == {"127.0.0.1"}
        out = tmp_path / "results.parquet"
        p = subprocess.run([str(BIN / "paminsa"), "study", str(study_file), "--out", str(out), "--scheduler",
                            address, "--no-progress"], env=ENV, capture_output=True, text=True, timeout=300,
                           check=False)
        assert p.returncode == 0, p.stderr[-2000:]
        assert p.stdout.startswith("6 designs (6 evaluated now): 6 ok, 0 invalid, 0 failed")
        with Client(address) as c:
            counts = c.run_on_scheduler(lambda dask_scheduler: dict(
                dask_scheduler.task_prefixes["evaluate_chunk"].state_counts))
            assert len(c.scheduler_info()["workers"]) == 2
        assert counts["memory"] >= 2  # the designs ran on this cluster, in several tasks
        table = pd.read_parquet(out)
        same(table, serial[serial["status"] == "ok"].drop(columns=["l_B3", "l_B4"]).reset_index(drop=True))
        for name in ("results.md", "results_pareto.png", "results_scatter_matrix.png"):
            assert (tmp_path / name).stat().st_size > 0
    finally:
        for proc in reversed(started):
            proc.send_signal(signal.SIGTERM)
        for proc in reversed(started):
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def test_cli_errors(tmp_path, capsys):
    from paminsa_pin.cli import main

    assert main(["study", str(tmp_path / "missing.toml")]) == 2  # checked while parsing
    assert "cannot read" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text('[ranges]\nl_B7 = [0.1, 0.3]\n[sampling]\nn = 4\n')
    assert main(["study", str(bad)]) == 1
    assert "l_B7 is derived" in capsys.readouterr().err
    ok = tmp_path / "ok.toml"
    ok.write_text('[ranges]\nk = [2.5, 3.0]\n[sampling]\nmethod = "lhs"\nn = 2\n')
    assert main(["study", str(ok), "--scheduler", "serial", "--workers", "2"]) == 2
    assert "workers= sizes the embedded cluster" in capsys.readouterr().err
    assert main(["study", str(ok), "--scheduler", "local"]) == 2
    assert "must be 'serial' or an address tcp://host:port" in capsys.readouterr().err
    assert main(["study", str(ok), "--workers", "0"]) == 2
    assert "must be an integer ≥ 1 (worker processes)" in capsys.readouterr().err


def test_example_takes_help(tmp_path):
    script = ROOT / "examples" / "studies" / "k_and_balancing.py"
    proc = subprocess.run([sys.executable, str(script), "--help"], cwd=tmp_path, env=ENV, capture_output=True,
                          text=True, timeout=120, check=False)
    assert proc.returncode == 0 and proc.stdout.startswith("usage: k_and_balancing.py")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------- summary
def test_pareto_front_and_summary(serial, tmp_path):
    front = pareto_front(serial)
    ok = serial[serial["status"] == "ok"]
    objectives = ["max_static_torque", "peak_dynamic_torque", "moving_mass"]
    values = ok[objectives].to_numpy(float)
    for i, v in zip(ok.index, values):
        dominated = ((values <= v).all(axis=1) & (values < v).any(axis=1)).any()
        assert front[i] == (not dominated)
    assert not front[serial["status"] != "ok"].any()
    files = write_summary(serial, tmp_path / "summary.md")
    text = files[0].read_text()
    assert "8 designs: 6 ok, 1 invalid, 1 failed" in text
    assert "| max_static_torque [N·m] | peak_dynamic_torque [N·m] | moving_mass [kg] |" in text
    assert "magnification k must be > 1" in text
