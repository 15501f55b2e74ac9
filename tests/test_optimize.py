"""Design optimisation (paminsa_pin.study.optimize): fronts checked, determinism across schedulers,
resume after SIGKILL, a worker killed mid-generation, constraints, the tolerant dominance, the
job-queue path, the page in Chromium, and unguarded scripts on the embedded cluster.

Every cluster is real and local (127.0.0.1) and every process started is stopped by its pid.
Budgets are small (populations of 6, 3 generations, a pose sample of 20): the designs cost
0.25–1 s each on two shared cores.
"""

from __future__ import annotations

import html
import html.parser
import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import psutil
import pytest
from conftest import child_pids, kill_a_busy_worker
from distributed.diagnostics.plugin import SchedulerPlugin

from paminsa_pin import study
from paminsa_pin.study import optimizer as opt
from paminsa_pin.study import pareto, runner
from paminsa_pin.study.summary import pareto_front

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tests")])}  # the tests import conftest
POSES = study.PoseSample(20, 1)
SPACE = study.DesignSpace(ranges={"k": (2.2, 4.0), "l_B4": (0.55, 0.70)},
                          choices={"balance": ["none", "joint7", "B3:0.05"]})
OBJECTIVES = ["peak_dynamic_torque", "moving_mass"]
CONSTRAINTS = {"max_static_torque": ("<=", 1e-6)}  # statically balanced
OBJECTIVES3 = ("max_static_torque", "peak_dynamic_torque", "moving_mass")  # the study summary's
ARGS = {"population": 6, "generations": 3, "seed": 3, "poses": POSES, "progress": False}


def same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Bit for bit equal, but for evaluation_s (wall time)."""
    pd.testing.assert_frame_equal(a.drop(columns="evaluation_s").reset_index(drop=True),
                                  b.drop(columns="evaluation_s").reset_index(drop=True), check_exact=True)


@pytest.fixture(scope="module")
def serial() -> opt.OptimizationResult:
    return study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS, scheduler="serial", **ARGS)


# ---------------------------------------------------------------------------- the front, checked
def test_front_is_the_feasible_nondominated_set(serial):
    table, front = serial.table, serial.front
    assert table["design_id"].is_unique and len(front) >= 2
    assert set(table["generation"]) == {0, 1, 2}
    assert serial.history["asked"].sum() >= len(table) == serial.history["evaluated"].sum()
    assert table.attrs["evaluated"] == len(table)
    assert front["feasible"].all()
    static = table["max_static_torque"].to_numpy(dtype=float, na_value=np.inf)
    np.testing.assert_array_equal(table["feasible"], (table["status"] == "ok") & (static <= 1e-6 + 1e-9))
    assert (~table["feasible"]).any()  # unbalanced designs were asked for, and are off the front
    values = serial.objective_values()
    feasible = table["feasible"].to_numpy()
    on_front = table["design_id"].isin(front["design_id"]).to_numpy()
    atol = pareto.tolerances(OBJECTIVES)
    dominated = pareto.dominated_by(values, values[feasible], atol)
    assert not dominated[on_front].any()  # no feasible design dominates a front design
    assert dominated[feasible & ~on_front].any(axis=1).all()  # every other feasible one is dominated
    # the hypervolume of the archive grows (fixed normalisation), and the final front holds the extremes
    assert np.all(np.diff(serial.hypervolume) >= 0) and serial.hypervolume[-1] > 0
    np.testing.assert_array_equal(serial.reference["ideal"], values[on_front].min(axis=0))
    assert list(serial.history["front_size"])[-1] == len(front)


def test_front_designs_re_evaluated_on_a_finer_pose_sample(serial):
    """Feasibility checked on 10× more poses, by a second route (evaluate, one design at a time)."""
    for _, row in serial.front.head(3).iterrows():
        design = {"k": row["k"], "l_B4": row["l_B4"], "balance": row["balance"]}
        fine = study.evaluate(design, poses=study.PoseSample(200, 7))
        assert fine["design_id"] == row["design_id"] and fine["status"] == "ok"
        assert fine["max_static_torque"] <= 1e-9  # balanced everywhere, not only on the 20 poses
        assert fine["peak_dynamic_torque"] == row["peak_dynamic_torque"]  # the trajectory does not depend on poses
        assert fine["moving_mass"] == row["moving_mass"]


# ---------------------------------------------------------------------------- schedulers, determinism
def test_embedded_cluster_gives_the_same_front_bit_for_bit(serial):
    before = child_pids()
    result = study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS, scheduler=None, workers=1, **ARGS)
    same(result.front, serial.front)
    same(result.table, serial.table)
    np.testing.assert_array_equal(result.hypervolume, serial.hypervolume)
    deadline = time.monotonic() + 10
    while child_pids() - before and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not child_pids() - before


class DoneTasks(SchedulerPlugin):
    """Scheduler plugin: how many evaluation tasks have finished."""

    name = "done-tasks"

    def __init__(self):
        self.done = 0

    def transition(self, key, start, finish, *args, **kwargs):
        if str(key).startswith("evaluate_chunk") and finish == "memory":
            self.done += 1


def test_two_workers_one_killed_mid_generation_same_front(serial):
    """On 2 workers, one is SIGKILLed while it evaluates a design of generation 1: nothing is lost
    (Dask reschedules it, the nanny restarts the worker) and the front is the serial one."""
    with runner.client_for(None, 2) as client:
        client.wait_for_workers(2, timeout=60)
        plugin = DoneTasks()
        client.cluster.scheduler.add_plugin(plugin)
        result = kill_a_busy_worker(client, lambda: study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS,
                                                                    scheduler=client, **ARGS),
                                    busy=lambda: plugin.done > ARGS["population"], wait_s=120)
    same(result.front, serial.front)
    same(result.table, serial.table)


def test_sigkill_and_resume_equal_an_uninterrupted_run(serial, tmp_path, monkeypatch):
    out = tmp_path / "opt.parquet"
    code = ("from paminsa_pin import study; from tests.test_optimize import SPACE, OBJECTIVES, CONSTRAINTS, ARGS; "
            f"study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS, scheduler='serial', out={str(out)!r}, **ARGS)")
    proc = subprocess.Popen([sys.executable, "-c", code], env=ENV, cwd=ROOT)
    parts = out.with_name(out.name + ".parts")
    try:
        deadline = time.monotonic() + 120
        while len(list(parts.glob("part-*.parquet"))) < 8 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        proc.send_signal(signal.SIGKILL)  # mid-generation 1, possibly mid-write
        proc.wait()
    assert not out.exists()
    stored = {i for p in parts.glob("part-*.parquet") for i in pd.read_parquet(p)["design_id"]}
    assert 8 <= len(stored) < len(serial.table)
    calls: list[str] = []
    evaluate_chunk = runner.evaluate_chunk

    def counted(chunk, *args):
        calls.extend(study.evaluate(d, poses=POSES)["design_id"] for d in chunk)
        return evaluate_chunk(chunk, *args)

    monkeypatch.setattr(runner, "evaluate_chunk", counted)
    resumed = study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS, scheduler="serial", out=out, **ARGS)
    assert not stored & set(calls)  # nothing stored is evaluated again
    assert len(calls) == resumed.table.attrs["evaluated"] == len(serial.table) - len(stored)
    same(resumed.front, serial.front)
    same(resumed.table, serial.table)
    same(pd.read_parquet(out), serial.table)  # consolidated: every generation's rows
    calls.clear()
    again = study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS, scheduler="serial", out=out, **ARGS)
    assert calls == [] and again.table.attrs["evaluated"] == 0
    same(again.front, serial.front)


# ---------------------------------------------------------------------------- search quality
def test_hypervolume_beats_sobol_and_reaches_a_dense_grid():
    """k and l_B4, unbalanced, peak dynamic torque against max static torque: the optimiser's front
    (≤ 20 evaluations) against a Sobol sample of as many designs and a 14 × 14 grid (≈ 10×)."""
    space = study.DesignSpace(ranges={"k": (2.2, 4.0), "l_B4": (0.55, 0.70)})
    objectives = ["peak_dynamic_torque", "max_static_torque"]
    args = {**ARGS, "population": 5, "generations": 4, "seed": 1}
    result = study.optimize(space, objectives, scheduler=None, workers=2, **args)
    n = len(result.table)
    with runner.client_for(None, 2) as client:
        with warnings.catch_warnings():  # n is not a power of 2: scipy says so
            warnings.simplefilter("ignore", UserWarning)
            designs = space.sample(n, method="sobol", seed=1)
        sobol = study.run(designs, scheduler=client, poses=POSES, progress=False)
        grid = study.run(space.grid(14), scheduler=client, poses=POSES, progress=False)
    assert len(grid) >= 9.5 * n and (grid["status"] == "ok").all()

    def front_values(table):
        return table[objectives].to_numpy(dtype=float)[pareto_front(table, objectives).to_numpy()]

    fronts = {name: front_values(t) for name, t in (("opt", result.table), ("sobol", sobol), ("grid", grid))}
    everything = np.vstack(list(fronts.values()))
    lower, upper = everything.min(axis=0), everything.max(axis=0)  # one normalisation for all three
    hv = {name: pareto.hypervolume(v, lower, upper) for name, v in fronts.items()}
    assert hv["opt"] >= hv["sobol"], hv
    assert hv["opt"] >= 0.95 * hv["grid"], hv


# ---------------------------------------------------------------------------- constraints
def test_all_infeasible_says_so():
    result = study.optimize(SPACE, OBJECTIVES, constraints={"moving_mass": ("<=", 5.0)}, scheduler="serial",
                            **{**ARGS, "population": 4, "generations": 1})
    assert result.status == "infeasible" and len(result.front) == 0
    assert not result.table["feasible"].any() and (result.hypervolume == 0).all()
    lightest = result.table["moving_mass"].astype(float).min()
    assert result.message == (f"no feasible design among the {len(result.table)} evaluated ({len(result.table)} ok): "
                              f"the constraints moving_mass <= 5 (closest: {lightest:.6g} kg) are not met together")


def test_failed_designs_are_infeasible_and_never_on_the_front(monkeypatch):
    """k ≥ 3.5 made to fail: those designs rank below every evaluated one and stay off the front."""
    evaluate_chunk = runner.evaluate_chunk

    def failing(chunk, *args):
        rows = evaluate_chunk(chunk, *args)
        for row in rows:
            if row["k"] >= 3.5:
                row.update(status="failed", error="RuntimeError: made to fail", **dict.fromkeys(study.METRICS))
        return rows

    monkeypatch.setattr(runner, "evaluate_chunk", failing)
    space = study.DesignSpace(ranges={"k": (2.2, 4.0)}, choices={"balance": ["joint7"]})
    result = study.optimize(space, OBJECTIVES, scheduler="serial", **{**ARGS, "population": 4, "generations": 2})
    failed = result.table["status"] == "failed"
    assert failed.any() and not result.table.loc[failed, "feasible"].any()
    assert (result.front["k"] < 3.5).all() and len(result.front) >= 1
    F, G = opt._pymoo_values(pd.DataFrame([{"ok": False, "moving_mass": np.nan, "peak_dynamic_torque": np.nan}]),
                             result.objectives, (), pareto.tolerances(OBJECTIVES))
    assert (G == opt.FAILED_VIOLATION).all() and np.isfinite(F).all()


def test_bad_arguments_are_refused_before_any_work():
    for kwargs, match in [
        ({"objectives": ["torque"]}, "unknown objective metric 'torque'"),
        ({"objectives": ["evaluation_s"]}, "evaluation_s .wall time. cannot be an objective"),
        ({"objectives": []}, "at least one objective"),
        ({"objectives": ["moving_mass", "-moving_mass"]}, "given twice"),
        ({"objectives": ["moving_mass"], "maximize": ["gci"]}, "not one of the objectives"),
        ({"objectives": ["moving_mass"], "constraints": {"moving_mass": ("<", 3)}}, "must be"),
        ({"objectives": ["moving_mass"], "constraints": {"moving_mass": ("<=", float("nan"))}}, "finite"),
        ({"objectives": ["moving_mass"], "algorithm": "cmaes"}, "algorithm must be one of"),
        ({"objectives": ["moving_mass"], "population": 2}, "population must be ≥ 4"),
        ({"objectives": ["moving_mass"], "generations": 0}, "generations must be an int ≥ 1"),
        ({"objectives": ["moving_mass"], "scheduler": "serial", "workers": 2}, "workers= sizes"),
    ]:
        with pytest.raises(ValueError, match=match):
            study.optimize(SPACE, scheduler=kwargs.pop("scheduler", "serial"), **kwargs)
    with pytest.raises(ValueError, match="space must be a DesignSpace"):
        study.optimize({"k": (2, 3)}, ["moving_mass"])


def test_maximised_objective_and_nsga3():
    result = study.optimize(SPACE, ["moving_mass", "-singularity_free_radius"], algorithm="nsga3",
                            constraints=CONSTRAINTS, scheduler="serial", **{**ARGS, "generations": 2})
    assert result.objectives[1] == opt.Objective("singularity_free_radius", -1)
    values = result.objective_values(result.front)
    np.testing.assert_array_equal(values[:, 1], -result.front["singularity_free_radius"].astype(float))
    assert len(result.front) >= 1 and result.front["feasible"].all()


# ---------------------------------------------------------------------------- tolerant dominance
def test_round_off_is_not_a_difference():
    atol = pareto.tolerances(["max_static_torque", "peak_dynamic_torque"])
    np.testing.assert_array_equal(atol, [1e-9, 1e-9])
    a = np.array([[9.1e-14, 4.0], [3.9e-14, 4.0], [3.9e-14, 4.0 + 1e-12], [0.0, 4.5], [2.0, 3.0]])
    # 9.1e-14 and 3.9e-14 N·m are both 0: the first two are equal, the third only worse by round-off
    np.testing.assert_array_equal(pareto.nondominated(a, atol), [True, True, True, False, True])
    # without the tolerance round-off ranks them, and 0 N·m "beats" 3.9e-14 N·m at 0.5 N·m more peak torque
    plain = pareto.nondominated(a, np.zeros(2), rtol=0.0)
    np.testing.assert_array_equal(plain, [False, True, False, True, True])
    big = np.array([[1e6, 1.0], [1e6 * (1 + 1e-10), 1.0 - 1e-12]])  # relative: 1e-10 of 1e6 is round-off
    assert pareto.nondominated(big, np.zeros(2)).all()
    assert [f.tolist() for f in pareto.fronts(a, atol)] == [[0, 1, 2, 4], [3]]


def test_k_and_balancing_front_ignores_round_off():
    """The balanced designs of examples/studies/k_and_balancing.toml (here k = 2.5 … 3.5 of its
    grid, on a small pose sample): their static torques are round-off (1e-14 N·m), which used to
    keep on the summary's front designs worse in peak torque and mass than another balanced one."""
    from paminsa_pin.study.config import load_study

    spec = load_study(ROOT / "examples" / "studies" / "k_and_balancing.toml")
    designs = [d for d in spec.designs if d["balance"] != "none" and 2.4 < d["k"] < 3.6]
    table = study.run(designs, scheduler="serial", poses=POSES, progress=False)
    static = table["max_static_torque"].astype(float)
    assert (static < 1e-12).all() and static.nunique() > 1  # round-off, and not all alike
    front = pareto_front(table).to_numpy()
    values = table[["peak_dynamic_torque", "moving_mass"]].astype(float).to_numpy()
    for i in range(len(table)):  # the static torques all equal (0): the two others decide
        better = [j for j in range(len(table)) if (values[j] <= values[i]).all() and (values[j] < values[i]).any()]
        assert front[i] == (not better), (i, better)
    plain = pareto.nondominated(table[list(OBJECTIVES3)].astype(float).to_numpy(), np.zeros(3), rtol=0.0)
    assert (plain & ~front).any()  # round-off as a difference kept dominated designs on the front


# ---------------------------------------------------------------------------- the job-queue path
def test_optimisation_on_dask_jobqueue_local_jobs(serial):
    """dask-jobqueue's local job class: the job-queue machinery writes the job scripts and starts
    them as local processes; an optimisation runs end to end on them, on 127.0.0.1."""
    from dask.distributed import Client
    from dask_jobqueue.local import LocalCluster as JobQueueCluster

    with JobQueueCluster(cores=1, processes=1, memory="2GB",
                         scheduler_options={"host": "127.0.0.1", "dashboard_address": None},
                         worker_extra_args=["--host", "127.0.0.1"], python=sys.executable) as cluster:
        assert "distributed.cli.dask_worker" in cluster.job_script()
        cluster.scale(jobs=2)
        with Client(cluster) as client:
            client.wait_for_workers(2, timeout=120)
            pids = set(client.run(os.getpid).values())
            assert pids.isdisjoint({os.getpid()})
            result = study.optimize(SPACE, OBJECTIVES, constraints=CONSTRAINTS, scheduler=client, **ARGS)
            addresses = list(client.scheduler_info()["workers"])
        assert all(a.startswith("tcp://127.0.0.1:") for a in addresses)
    deadline = time.monotonic() + 20
    while any(psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE for p in pids) \
            and time.monotonic() < deadline:
        time.sleep(0.2)
    for pid in pids:  # the jobs' workers, stopped by their ids if the job queue did not
        if psutil.pid_exists(pid) and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
            os.kill(pid, signal.SIGKILL)
            pytest.fail(f"job worker {pid} outlived its cluster")
    same(result.front, serial.front)


# ---------------------------------------------------------------------------- the page
OPT_TOML = """base = "paper"
[ranges]
k = [2.2, 4.0]
[choices]
balance = ["none", "joint7", "B3:0.05"]
[objectives]
minimize = ["peak_dynamic_torque", "moving_mass", "max_static_torque"]
[constraints]
peak_dynamic_torque = ["<=", 24.0]
[optimizer]
population = 6
generations = 2
seed = 2
[poses]
n = 20
seed = 1
"""


class _Points(html.parser.HTMLParser):
    """Counts, per plot div id, plotly's drawn markers (``path.point``) in each scatter trace."""

    def __init__(self):
        super().__init__()
        self.div: str | None = None
        self.depth = 0
        self.traces: dict[str, list[int]] = {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "div" and a.get("id") in ("front-2d", "parallel", "hypervolume", "front-3d"):
            self.div, self.depth = a["id"], 0
            self.traces[self.div] = []
        if self.div is None:
            return
        self.depth += tag == "div"
        cls = (a.get("class") or "").split()
        if tag == "g" and "trace" in cls and "scatter" in cls:
            self.traces[self.div].append(0)
        if tag == "path" and "point" in cls and self.traces[self.div]:
            self.traces[self.div][-1] += 1

    def handle_endtag(self, tag):
        if self.div is not None and tag == "div":
            self.depth -= 1
            if self.depth < 0:
                self.div = None


def test_cli_optimize_page_in_chromium_and_report_of_a_front_design(chromium, tmp_path):
    from paminsa_pin.cli import main

    study_file = tmp_path / "OPT.toml"
    study_file.write_text(OPT_TOML)
    out = tmp_path / "opt"
    assert main(["optimize", str(study_file), "--out", str(out), "--scheduler", "serial", "--no-progress"]) == 0
    table = pd.read_parquet(out / "table.parquet")
    front = table[table["design_id"].isin([p.stem for p in (out / "designs").glob("*.toml")])]
    n_front = len(list((out / "designs").glob("*.toml")))
    assert n_front == len(front) >= 2 and front["feasible"].all()
    history = pd.read_csv(out / "history.csv")
    assert list(history["generation"]) == [0, 1]
    page = out / "front.html"
    assert "<script src=" not in page.read_text()  # plotly.js is embedded: the page opens offline
    profile = tmp_path / "chromium-profile"
    cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={profile}",
           "--enable-logging=stderr", "--v=0", "--virtual-time-budget=8000", "--dump-dom", f"file://{page}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    console = [line for line in proc.stderr.splitlines() if "CONSOLE" in line]
    assert not [line for line in console if "error" in line.lower() or "Uncaught" in line], console
    parser = _Points()
    parser.feed(proc.stdout)
    assert set(parser.traces) >= {"front-2d", "front-3d", "parallel", "hypervolume"}, parser.traces.keys()
    drawn = parser.traces["front-2d"]
    assert drawn[-1] == n_front  # the last trace is the front: one marker per front design
    assert sum(drawn) == (table["status"] == "ok").sum()  # with the dominated and infeasible ones
    assert 'class="parcoords"' in proc.stdout or "parcoords" in proc.stdout
    # a front design's parameter file is reported by paminsa report
    design_file = next((out / "designs").glob("*.toml"))
    row = table.set_index("design_id").loc[design_file.stem]
    report = tmp_path / "report"
    p = subprocess.run([str(BIN / "paminsa"), "report", "--params", str(design_file), "--out", str(report),
                        "--resolution", "5", "--json"], capture_output=True, text=True, timeout=600, env=ENV)
    assert p.returncode == 0, p.stderr[-2000:]
    numbers = json.loads(p.stdout)
    assert numbers["model"]["total_mass_kg"] == row["moving_mass"]  # the design itself, counterweights included
    assert numbers["as_given"]["balanced"] == (row["max_static_torque"] <= 1e-9)


# ---------------------------------------------------------------------------- unguarded scripts
SCRIPT = """from paminsa_pin import study
table = study.run([{"k": 2.8, "balance": "joint7"}], scheduler=None, workers=1, poses=study.PoseSample(20, 1),
                  progress=False)
print("rows", len(table), list(table["status"]))
"""


@pytest.mark.parametrize("how", ["file", "stdin", "-c"])
def test_unguarded_script_on_the_embedded_cluster(how, tmp_path):
    """The README's study.run(..., scheduler=None) pasted into a script without a __main__ guard."""
    script = tmp_path / "study_script.py"
    script.write_text(SCRIPT)
    argv = {"file": [sys.executable, str(script)], "stdin": [sys.executable, "-"],
            "-c": [sys.executable, "-c", SCRIPT]}[how]
    p = subprocess.run(argv, input=SCRIPT if how == "stdin" else None, capture_output=True, text=True,
                       timeout=300, env=ENV, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stdout.strip().splitlines()[-1] == "rows 1 ['ok']"
    assert "Traceback" not in p.stderr and "Nanny failed" not in p.stderr


def test_script_rerun_in_a_child_says_what_to_add(tmp_path):
    """A script whose own spawned child re-runs its top level (its own multiprocessing): the
    embedded cluster is refused in the child with the one line naming the guard."""
    script = tmp_path / "pool_script.py"
    script.write_text("import multiprocessing as mp\nfrom paminsa_pin.study import runner\n"
                      "try:\n    runner.check_not_rerun_main()\n    print('main ok')\n"
                      "except runner.MainModuleRerun as exc:\n    print('child:', exc)\n"
                      "p = mp.get_context('spawn').Process(target=print, args=('target',))\n"
                      "p.start()\np.join()\n")
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, env=ENV,
                       cwd=tmp_path)
    lines = p.stdout.splitlines()
    assert lines[0] == "main ok"
    assert f"child: {runner.GUARD_HINT}" in lines
    assert 'if __name__ == "__main__":' in runner.GUARD_HINT


def test_cli_optimize_errors(tmp_path, capsys):
    from paminsa_pin.cli import main

    base = 'base = "paper"\n[ranges]\nk = [2.2, 4.0]\n'
    cases = [
        ("", "no [objectives] table"),
        ('[objectives]\nminimize = ["torque"]\n', "unknown objective metric 'torque'"),
        ('[objectives]\nminimize = ["moving_mass"]\n[constraints]\nmoving_mass = ["<", 3]\n', "constraint moving_mass"),
        ('[objectives]\nminimize = ["moving_mass"]\n[optimizer]\npopulations = 3\n', "unknown key(s) ['populations']"),
        ('[constraints]\nmoving_mass = ["<=", 3]\n', "[constraints] need [objectives]"),
    ]
    for i, (text, message) in enumerate(cases):
        path = tmp_path / f"bad{i}.toml"
        path.write_text(base + text)
        assert main(["optimize", str(path), "--out", str(tmp_path / f"o{i}"), "--scheduler", "serial"]) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err and str(path) in err, err
    assert main(["study", str(tmp_path / "bad0.toml"), "--out", str(tmp_path / "r.parquet")]) == 1
    assert "no [sampling] table" in capsys.readouterr().err
    assert main(["optimize", str(tmp_path / "bad0.toml"), "--out", str(tmp_path / "no" / "such")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_study_summary_writes_the_page_and_the_front_designs(serial, tmp_path):
    """paminsa study's summary: the same page for the three-objective front, and its parameter files."""
    from paminsa_pin.study.summary import write_summary

    table = serial.table.drop(columns=["generation", "feasible"])
    files = write_summary(table, tmp_path / "results.md", base=SPACE.base)
    front = pareto_front(table)
    page = tmp_path / "results.html"
    assert page in files and "results.html" in (tmp_path / "results.md").read_text()
    meta = json.loads(html.unescape(page.read_text().split("data-study='")[1].split("'")[0]))
    assert meta["front_size"] == front.sum() >= 1
    written = sorted(p.stem for p in (tmp_path / "designs").glob("*.toml"))
    assert written == sorted(table.loc[front, "design_id"])
    from paminsa_pin.parameters import PaminsaParameters
    from paminsa_pin.robot import Paminsa

    row = table[front].iloc[0]
    assert Paminsa(PaminsaParameters.from_toml(tmp_path / "designs" / f"{row['design_id']}.toml")).total_mass \
        == row["moving_mass"]
