"""The ``paminsa`` command: happy paths (JSON checked against the API), its conventions (version,
usage, serving until Ctrl-C, the angle rule, JSON units, exit codes by class of error, Ctrl-C,
arguments checked before any work, the efforts CSV) and the examples' ``--help``.

In-process through ``cli.main`` where only output and status matter; through a subprocess where
signals, servers or the interpreter's exit code do."""

from __future__ import annotations

import importlib.metadata
import json
import os
import re
import select
import signal
import subprocess
import sys
import time
import tomllib
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import paminsa_pin as pp
from paminsa_pin import _version, cli
from paminsa_pin.cli import EFFORT_UNITS, POSE_UNITS, Q_A_UNITS, main
from paminsa_pin.cli_types import UsageError, parse_pose, parse_quantity
from paminsa_pin.paper import PaperModel

ROOT = Path(__file__).resolve().parents[1]
S_ARGS = ["0.05", "-0.03", "60deg", "-300mm"]
S = np.array([0.05, -0.03, np.pi / 3, -0.3])
WAYPOINTS = "x,y,theta,z\n0,0,0,-0.3\n0.05,-0.03,1.0,-0.35\n"


def call(capsys, *args) -> tuple[int, str, str]:
    """``paminsa ARGS`` in this process: (exit status, stdout, stderr)."""
    status = main(list(args))
    out = capsys.readouterr()
    return status, out.out, out.err


def call_json(capsys, *args) -> dict:
    status, out, err = call(capsys, *args, "--json")
    assert status == 0, err
    return json.loads(out)


def one_line_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def popen(*args, cwd=None) -> subprocess.Popen:
    """``paminsa ARGS`` in a subprocess (unbuffered byte pipes) that takes SIGINT as a terminal's
    Ctrl-C, even if this process ignores it."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen([sys.executable, "-m", "paminsa_pin", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, bufsize=0, env=env, cwd=cwd,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def stop(proc: subprocess.Popen) -> None:
    """End ``proc`` if a failed assertion left it running: Ctrl-C first (it stops the meshcat server
    it started), then SIGKILL."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()


def read_until(proc: subprocess.Popen, marker: str, timeout: float = 300) -> list[str]:
    """The stdout lines of ``proc`` up to the first one containing ``marker``."""
    lines, deadline = [], time.monotonic() + timeout
    while (left := deadline - time.monotonic()) > 0 and select.select([proc.stdout], [], [], left)[0]:
        line = proc.stdout.readline().decode()  # raw pipe: reads no further than the line
        if not line:
            break
        lines.append(line)
        if marker in line:
            return lines
    raise AssertionError(f"no line with {marker!r} in {lines}")


# ---------------------------------------------------------------------------------- happy paths
def test_units_parsing():
    assert parse_quantity("60deg", "angle") == pytest.approx(np.pi / 3)
    assert parse_quantity("-300mm", "length") == pytest.approx(-0.3)
    assert parse_quantity("1.5e-1", "length") == 0.15
    assert np.allclose(parse_pose(S_ARGS), S)


def test_ik(capsys, robot):
    out = call_json(capsys, "ik", *S_ARGS)
    assert np.allclose(out["q_a"], robot.inverse_geometry(S), rtol=0, atol=1e-15)
    assert out["units"] == {"pose": POSE_UNITS, "q_a": Q_A_UNITS}


def test_statics(capsys, robot):
    out = call_json(capsys, "statics", *S_ARGS)
    assert np.allclose(out["static_torques"], robot.static_torques(S), rtol=1e-14)
    assert np.allclose(out["paper_static_torques"], PaperModel(robot.params).static_torques(S), rtol=1e-14)
    assert out["units"] == {"pose": POSE_UNITS, "static_torques": EFFORT_UNITS,
                            "paper_static_torques": EFFORT_UNITS}
    heavy = call_json(capsys, "statics", *S_ARGS, "--payload-mass", "5")
    heavy_ref = robot.static_torques(S, payload=pp.Payload(mass=5.0))
    assert np.allclose(heavy["static_torques"], heavy_ref, rtol=1e-14)


def test_balance(capsys, tmp_path):
    path = tmp_path / "balanced.toml"
    out = call_json(capsys, "balance", "--option", "B3", "--d", "0.05", "--out", str(path))
    ref = pp.balance(pp.PaminsaParameters.paper(), "B3", 0.05)
    assert out["mass_per_leg"] == pytest.approx(ref.counterweights[0].mass, rel=1e-15)
    assert out["max_abs_tau_M1_M3"] < 1e-9
    assert pp.PaminsaParameters.from_toml(path) == ref
    # the written file drives the other subcommands
    again = call_json(capsys, "statics", *S_ARGS, "--params", str(path))
    assert np.abs(again["static_torques"][:3]).max() < 1e-9


def test_dynamics(capsys, robot, tmp_path):
    wp = tmp_path / "wp.csv"
    wp.write_text(WAYPOINTS)
    out = call_json(capsys, "dynamics", "--trajectory", str(wp))
    traj = pp.trajectory.load_waypoints(wp, robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert out["samples"] == len(traj)
    assert out["duration"] == pytest.approx(traj.duration, rel=1e-15)
    assert np.allclose(out["peak_abs_effort"], np.abs(tau).max(0), rtol=1e-12)
    assert out["paper_rel_diff"] < 1e-8


def test_urdf(capsys, tmp_path):
    assert call(capsys, "urdf", "--out", str(tmp_path))[0] == 0
    from paminsa_pin.description import PAPER_SIDECAR, PAPER_URDF

    assert (tmp_path / "paminsa.urdf").read_text() == PAPER_URDF.read_text()
    assert (tmp_path / "paminsa.yaml").read_text() == PAPER_SIDECAR.read_text()


def test_mjcf(capsys, tmp_path):
    from paminsa_pin.export import to_mjcf

    path = tmp_path / "paminsa.xml"
    assert call(capsys, "mjcf", "--out", str(path))[0] == 0
    assert path.read_text() == to_mjcf()
    mujoco = pytest.importorskip("mujoco", reason="MuJoCo extra not installed")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nu == 4 and model.neq == 11


def test_view_html(capsys, tmp_path):
    """``--html`` writes the page and exits without serving."""
    page = tmp_path / "view.html"
    status, out, _ = call(capsys, "view", "--pose", *S_ARGS, "--html", str(page))
    assert status == 0 and page.stat().st_size > 10_000
    assert f"written {page}" in out and "serving" not in out


# ---------------------------------------------------------------------------------- 1. version, usage
def test_version(capsys):
    installed = importlib.metadata.version("paminsa-pin")
    assert call(capsys, "--version") == (0, f"paminsa {installed}\n", "")
    assert pp.__version__ == installed


def test_version_from_pyproject_when_not_installed(monkeypatch):
    def not_installed(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", not_installed)
    expected = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert _version.read_version() == expected


def test_bare_command_prints_usage(capsys):
    status, out, err = call(capsys)
    assert status == 2 and out == ""
    assert err.startswith("usage: paminsa")
    for command in ("report", "ik", "statics", "balance", "dynamics", "view", "urdf", "mjcf"):
        assert re.search(rf"^\s+{command}\s", err, re.MULTILINE), command


# ---------------------------------------------------------------------------------- 2. view
def _children(pid: int) -> set[int]:
    kids = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids |= {int(p) for p in (task / "children").read_text().split()}
    return kids


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="reads child processes from /proc (Linux)")
def test_view_serves_until_ctrl_c():
    proc = popen("view", "--port", "0")
    try:
        lines = read_until(proc, "until Ctrl-C")
        match = re.fullmatch(r"serving (http://127\.0\.0\.1:\d+/static/) until Ctrl-C\n", lines[-1])
        assert match, lines
        url = match.group(1)
        with urllib.request.urlopen(url, timeout=30) as page:
            assert page.status == 200 and b"meshcat" in page.read().lower()
        servers = _children(proc.pid)
        assert len(servers) == 1
        proc.send_signal(signal.SIGINT)
        out, err = (b.decode() for b in proc.communicate(timeout=60))
    finally:
        stop(proc)
    assert proc.returncode == 0, err
    assert out == "stopped\n" and err == ""
    for pid in servers:
        assert not Path(f"/proc/{pid}").exists(), f"meshcat server {pid} still running"
    with pytest.raises(urllib.error.URLError):
        urllib.request.urlopen(url, timeout=5)


def test_view_seconds(capsys):
    status, out, err = call(capsys, "view", "--seconds", "0.2", "--port", "0")
    assert status == 0, err
    assert re.search(r"^serving http://127\.0\.0\.1:\d+/static/ for 0\.2 s$", out, re.MULTILINE), out


# ---------------------------------------------------------------------------------- 3. bare angles
@pytest.mark.parametrize("command", [["ik"], ["statics"], ["view", "--pose"]])
def test_bare_angle_above_two_pi_is_refused(capsys, command):
    status, out, err = call(capsys, *command, "0.05", "-0.03", "60", "-0.3")
    assert status == 2 and out == ""
    line = one_line_error(err)
    assert "60deg" in line and "60rad" in line and "2π" in line


def test_angle_rule_bounds():
    assert parse_quantity("6.28", "angle") == 6.28  # below 2π = 6.2832: radians as written
    assert parse_quantity("-6.28", "angle") == -6.28
    assert parse_quantity("60rad", "angle") == 60.0  # an explicit unit is taken as written
    assert parse_quantity("400deg", "angle") == pytest.approx(400 * np.pi / 180)
    for text in ("6.29", "-6.29", "60", "1e3"):
        with pytest.raises(UsageError, match=r"more than 2π"):
            parse_quantity(text, "angle")
    assert parse_quantity("60", "length") == 60.0  # the rule is for angles only


# ---------------------------------------------------------------------------------- 4. JSON
@pytest.mark.parametrize("command", [["urdf"], ["mjcf"], ["view", "--html", "x.html"]])
def test_json_refused_where_the_output_is_not_data(capsys, command):
    status, out, err = call(capsys, *command, "--json")
    assert status == 2 and out == ""
    assert "unrecognized arguments: --json" in one_line_error(err)


def test_json_units_one_shape(capsys, tmp_path):
    """``units`` maps output keys to a unit (scalars) or a list of units, one per component."""
    wp = tmp_path / "wp.csv"
    wp.write_text(WAYPOINTS)
    outputs = [call_json(capsys, "ik", *S_ARGS), call_json(capsys, "statics", *S_ARGS),
               call_json(capsys, "balance"), call_json(capsys, "dynamics", "--trajectory", str(wp))]
    for data in outputs:
        units = data.pop("units")
        assert units and isinstance(units, dict)
        for key, unit in units.items():
            if isinstance(unit, list):
                assert len(unit) == len(data[key]) and all(isinstance(u, str) for u in unit), key
            else:
                assert isinstance(unit, str) and not isinstance(data[key], list), key
    assert outputs[2]["option"] == "joint7"
    balance_units = call_json(capsys, "balance")["units"]
    assert balance_units == {"d": "m", "mass_per_leg": "kg", "added_mass": "kg", "max_abs_tau_M1_M3": "N·m",
                             "M4_force": "N"}
    dynamics_units = call_json(capsys, "dynamics", "--trajectory", str(wp))["units"]
    assert dynamics_units == {"duration": "s", "peak_abs_effort": ["N·m", "N·m", "N·m", "N"],
                              "paper_rel_diff": "1"}


# ---------------------------------------------------------------------------------- 5. exit codes
@pytest.mark.parametrize("option,command", [("--params", ["ik", *S_ARGS]), ("--trajectory", ["dynamics"]),
                                            ("--trajectory", ["view"])])
def test_unreadable_files_exit_2(capsys, tmp_path, option, command):
    """A missing file and a folder given as a file: one class, exit 2, 'cannot read FILE: reason'."""
    for path, reason in ((tmp_path / "none.txt", "No such file or directory"), (tmp_path, "Is a directory")):
        status, out, err = call(capsys, *command, option, str(path))
        assert status == 2 and out == ""
        assert f"cannot read {path}: {reason}" in one_line_error(err)


def test_malformed_waypoints_exit_2(capsys, tmp_path):
    bad = tmp_path / "wp.csv"
    bad.write_text("x,y,theta\n0,0,0\n")
    for command in (["dynamics"], ["view", "--seconds", "0.1"]):
        status, out, err = call(capsys, *command, "--trajectory", str(bad))
        assert status == 2 and out == ""  # the viewer does not start for a file it cannot use
        assert f"{bad}: the header must be x,y,theta,z" in one_line_error(err)


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root reads any file")
def test_file_without_read_permission_exit_2(capsys, tmp_path):
    path = tmp_path / "secret.toml"
    path.write_text("")
    path.chmod(0)
    status, _, err = call(capsys, "ik", *S_ARGS, "--params", str(path))
    assert status == 2 and f"cannot read {path}: Permission denied" in one_line_error(err)


@pytest.mark.parametrize(
    "args,status,message",
    [
        (["ik", "0", "0", "0", "-1.2"], 1, "leg 1 cannot assemble"),
        (["statics", "0", "0", "73.39deg", "-0.3"], 1, "condition number"),
        (["ik", "0", "0", "abc", "-0.3"], 2, "cannot read 'abc' as an angle"),
        (["ik", "0", "0", "0", "-0.3m2"], 2, "cannot read"),
        (["ik", "0", "0", "0", "nan"], 2, "cannot read"),
        (["ik", "0", "0", "0"], 2, "usage error"),
        (["frobnicate"], 2, "invalid choice"),
    ],
)
def test_bad_input(capsys, args, status, message):
    code, out, err = call(capsys, *args)
    assert code == status and out == ""
    assert message in one_line_error(err)


def test_domain_errors_exit_1(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry]\nk = 0.5\n")
    status, _, err = call(capsys, "ik", *S_ARGS, "--params", str(bad))
    assert status == 1 and "k must be > 1" in one_line_error(err)
    bad.write_text("[geometry]\nwheel = 3\n")
    status, _, err = call(capsys, "ik", *S_ARGS, "--params", str(bad))
    assert status == 1 and "unknown key" in one_line_error(err)


def test_working_mode(capsys, robot, tmp_path):
    """Beyond the type-II singularity (another working mode): exit 1 naming the option that accepts
    it; with ``--working-mode any`` the API's answer for that pose."""
    beyond = ["0.315", "0", "60deg", "-0.3"]
    pose = np.array([0.315, 0.0, np.pi / 3, -0.3])
    for command in ("ik", "statics"):
        status, out, err = call(capsys, command, *beyond)
        assert status == 1 and out == ""
        line = one_line_error(err)
        assert line.startswith("paminsa: error: pose in another working mode") and "--working-mode any" in line
    out = call_json(capsys, "statics", *beyond, "--working-mode", "any")
    assert np.allclose(out["static_torques"], robot.static_torques(pose, working_mode="any"), rtol=1e-14)
    out = call_json(capsys, "ik", *beyond, "--working-mode", "any")
    assert np.allclose(out["q_a"], robot.inverse_geometry(pose, working_mode="any"), rtol=0, atol=1e-15)
    wp = tmp_path / "wp.csv"
    wp.write_text("x,y,theta,z\n0,0,0,-0.3\n0.315,0,1.0471975511965976,-0.3\n")
    status, _, err = call(capsys, "dynamics", "--trajectory", str(wp))
    assert status == 1 and "working mode" in one_line_error(err)


# ---------------------------------------------------------------------------------- 6. Ctrl-C
MINIMAL = [["report"], ["ik", *S_ARGS], ["statics", *S_ARGS], ["balance"], ["dynamics"], ["view"], ["urdf"],
           ["mjcf"]]


@pytest.mark.parametrize("args", MINIMAL, ids=lambda a: a[0])
def test_interrupt_exits_130_with_one_line(capsys, monkeypatch, tmp_path, args):
    """Ctrl-C once the command works (here: while it loads the parameters)."""
    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli.PaminsaParameters, "paper", staticmethod(interrupted))
    assert call(capsys, *args) == (130, "", "paminsa: interrupted\n")
    assert list(tmp_path.iterdir()) == []


def test_interrupt_mid_construction_prints_one_line(capsys, monkeypatch, tmp_path):
    """Ctrl-C inside an object's constructor (tqdm's, seen in CI) leaves it half-built; its failing
    finaliser must not add an 'Exception ignored' traceback to the one line."""
    class HalfBuilt:
        def __init__(self):
            raise KeyboardInterrupt  # before the attribute __del__ needs

        def __del__(self):
            self.position.clear()

    def interrupted():
        HalfBuilt()

    def recorder(unraisable):  # what Python would print as "Exception ignored in ..."
        printed.append(unraisable.exc_type)

    printed: list = []
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli.PaminsaParameters, "paper", staticmethod(interrupted))
    monkeypatch.setattr(sys, "unraisablehook", recorder)
    assert call(capsys, "balance") == (130, "", "paminsa: interrupted\n")
    assert printed == [] and sys.unraisablehook is recorder  # nothing printed, the hook restored


def test_interrupt_inside_compiled_code_is_an_interrupt(capsys, tmp_path, monkeypatch):
    """numba's dispatcher, interrupted while it unpickles, raises a SystemError caused by the
    KeyboardInterrupt: still Ctrl-C, exit 130 and one line."""
    def interrupted():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise SystemError("<function _numba_unpickle> returned a result with an exception set") from exc

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli.PaminsaParameters, "paper", staticmethod(interrupted))
    assert call(capsys, "balance") == (130, "", "paminsa: interrupted\n")
    monkeypatch.setattr(cli.PaminsaParameters, "paper", staticmethod(lambda: 1 / 0))
    with pytest.raises(ZeroDivisionError):  # any other error is not taken for one
        main(["balance"])


SWALLOWED = """
import sys, time
from paminsa_pin import cli

class Finaliser:
    def __del__(self):
        raise KeyboardInterrupt  # Ctrl-C landing in a finaliser: Python only reports it

def paper():
    Finaliser()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 20:  # the work goes on, unless the interrupt is delivered again
        pass
    print("not interrupted", file=sys.stderr)
    sys.exit(3)

cli.PaminsaParameters.paper = staticmethod(paper)
sys.exit(cli.main(["balance"]))
"""


def test_interrupt_swallowed_by_a_finaliser_still_stops_the_command(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-c", SWALLOWED], capture_output=True, text=True, env=env, cwd=tmp_path,
                       timeout=120)
    assert (p.returncode, p.stdout, p.stderr) == (130, "", "paminsa: interrupted\n")
    assert time.monotonic() - t0 < 20


@pytest.mark.parametrize("progress", [False, True], ids=["json", "progress-bar"])
def test_ctrl_c_during_report(tmp_path, progress):
    """SIGINT while the report works: exit 130, one line (after the progress bar's own line, which
    ends first), no traceback, and no report folder left behind."""
    out = tmp_path / "rep"
    proc = popen("report", *([] if progress else ["--json"]), "--resolution", "20", "--out", str(out),
                 cwd=tmp_path)

    def started() -> bool:  # a temporary folder beside rep, or files in rep
        return any(p.name != "rep" or any(p.iterdir()) for p in tmp_path.iterdir())

    try:
        while proc.poll() is None and not started():
            time.sleep(0.01)  # until the report has started writing
        proc.send_signal(signal.SIGINT)
        stdout, stderr = (b.decode() for b in proc.communicate(timeout=300))
    finally:
        stop(proc)
    assert proc.returncode == 130, stderr
    assert stdout == "" and "Traceback" not in stderr
    if progress:
        bar, _, last = stderr.rpartition("paminsa: interrupted\n")
        assert last == "", stderr
        assert bar == "" or (bar.startswith("\rpaminsa report:") and bar.endswith("]\n")), stderr
    else:
        assert stderr == "paminsa: interrupted\n"
    assert list(tmp_path.iterdir()) == [], "a partial report was left behind"


# ---------------------------------------------------------------------------------- 7. checked before work
@pytest.mark.parametrize(
    "args,message",
    [
        (["view", "--seconds", "-1"], "argument --seconds: must be a number > 0 (s), got '-1'"),
        (["view", "--seconds", "0"], "argument --seconds: must be a number > 0 (s)"),
        (["view", "--pose", *S_ARGS, "--trajectory", "wp.csv"], "not allowed with argument"),
        (["view", "--url", "http://127.0.0.1:7000/static/"], "zmq url"),
        (["report", "--resolution", "0"], "argument --resolution: must be an integer ≥ 2"),
        (["report", "--resolution", "1"], "argument --resolution: must be an integer ≥ 2"),
        (["report", "--out", "no/such/folder/report"], "folder 'no/such/folder' does not exist"),
        (["report", "--out", "wp.csv"], "it is a file, not a folder"),
        (["statics", *S_ARGS, "--payload-mass", "-1"], "argument --payload-mass: must be a number ≥ 0 (kg)"),
        (["statics", *S_ARGS, "--payload-offset", "0", "inf", "0"], "must be a finite number (m)"),
        (["balance", "--d", "0.05"], "--d applies to --option B3 or B8 only"),
        (["balance", "--option", "B3"], "--option B3 needs --d"),
        (["balance", "--option", "B8", "--d", "-0.05"], "argument --d: must be a number > 0 (m)"),
        (["balance", "--out", "no/such/balanced.toml"], "folder 'no/such' does not exist"),
        (["dynamics", "--out", "no/such/efforts.csv"], "folder 'no/such' does not exist"),
        (["dynamics", "--out", "."], "it is a folder"),
        (["view", "--html", "no/such/page.html"], "folder 'no/such' does not exist"),
        (["urdf", "--out", "no/such/dir"], "folder 'no/such' does not exist"),
        (["mjcf", "--out", "no/such/paminsa.xml"], "folder 'no/such' does not exist"),
        (["view", "--url", "tcp://127.0.0.1:6000", "--port", "0"], "--host and --port apply to the server view"),
        (["view", "--host", "example.org"], "argument --host: must be an IP address like 127.0.0.1"),
        (["view", "--port", "70000"], "argument --port: must be a port number in [0, 65535]"),
        (["report", "--engines", "adams"], "argument --engines: must be engine names among mujoco, exudyn"),
    ],
)
def test_arguments_checked_before_any_work(capsys, monkeypatch, tmp_path, args, message):
    def work_started(*_):
        raise AssertionError("work started before the arguments were checked")

    monkeypatch.chdir(tmp_path)
    (tmp_path / "wp.csv").write_text(WAYPOINTS)
    for name in ("paper", "from_toml"):
        monkeypatch.setattr(cli.PaminsaParameters, name, staticmethod(work_started))
    status, out, err = call(capsys, *args)
    assert status == 2 and out == ""
    assert message in one_line_error(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["wp.csv"]


def test_report_refuses_to_replace_the_current_folder(capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    status, out, err = call(capsys, "report", "--out", ".")
    assert status == 2 and out == ""
    assert "is the current folder or contains it" in one_line_error(err)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------- 8. examples
@pytest.mark.parametrize("example", ["torque_maps.py", "figs_6_7.py", "mujoco_validation.py", "adept_cycle.py"])
def test_examples_take_help(tmp_path, example):
    before = sorted(p.name for p in (ROOT / "examples").iterdir())
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for args, status in ((["--help"], 0), (["--frobnicate"], 2)):
        proc = subprocess.run([sys.executable, str(ROOT / "examples" / example), *args], cwd=tmp_path,
                              env=env, capture_output=True, text=True, timeout=300, check=False)
        assert proc.returncode == status, proc.stderr
        assert (proc.stdout if status == 0 else proc.stderr).startswith("usage: ")
    assert list(tmp_path.iterdir()) == []
    assert sorted(p.name for p in (ROOT / "examples").iterdir()) == before


# ---------------------------------------------------------------------------------- 9. efforts CSV
def test_efforts_csv(capsys, robot, tmp_path):
    wp, path = tmp_path / "wp.csv", tmp_path / "efforts.csv"
    wp.write_text(WAYPOINTS)
    assert call(capsys, "dynamics", "--trajectory", str(wp), "--out", str(path))[0] == 0
    header, *rows = path.read_text(encoding="utf-8").splitlines()
    assert header == "t [s],x [m],y [m],theta [rad],z [m],tau1 [N·m],tau2 [N·m],tau3 [N·m],f4 [N]"
    fields = [field for row in rows for field in row.split(",")]
    digits = [len(re.sub(r"\D", "", field.split("e")[0]).lstrip("0")) for field in fields]
    assert max(digits) == 9  # significant digits
    data = np.loadtxt(path, delimiter=",", skiprows=1, encoding="utf-8")
    traj = pp.trajectory.load_waypoints(wp, robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    expected = np.column_stack([traj.t, traj.pose, tau])
    assert data.shape == (len(traj), 9)
    assert np.all(np.abs(data - expected) <= 5e-9 * np.abs(expected))  # %.9g: half a unit of the 9th digit


# ---------------------------------------------------------------------------------- 10. start-up in proportion
HEAVY = ("numpy", "pinocchio", "numba", "scipy", "matplotlib", "dask", "distributed", "pandas", "meshcat", "tornado")


def imported_by(*args: str) -> set[str]:
    """The top-level packages ``python -X importtime -m paminsa_pin ARGS`` imports (its status 0)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "paminsa_pin", *args], capture_output=True,
                       text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    names = [line.rsplit("|", 1)[1].strip() for line in p.stderr.splitlines() if line.startswith("import time:")]
    return {n.split(".")[0] for n in names} | set(names)


@pytest.mark.parametrize("args", [["--version"], ["--help"], ["statics", "--help"], ["report", "--help"]],
                         ids=" ".join)
def test_the_parser_imports_nothing_heavy(args):
    assert imported_by(*args) & set(HEAVY) == set()


def test_a_one_pose_statics_imports_only_what_it_uses():
    modules = imported_by(*["statics", *S_ARGS])
    assert {"numpy", "pinocchio", "paminsa_pin.statics", "paminsa_pin.paper"} <= modules  # the work
    unused = {"numba", "scipy", "matplotlib", "dask", "pandas", "meshcat", "tqdm",  # the kernels interpreted
              "paminsa_pin.report", "paminsa_pin.simulation", "paminsa_pin.maps", "paminsa_pin.visualize"}
    assert modules & unused == set()


def test_every_subcommand_prints_its_full_usage(capsys):
    parser = cli.build_parser()
    commands = parser._subparsers._group_actions[0].choices  # the subparsers, by name
    assert list(commands) == ["report", "ik", "statics", "balance", "dynamics", "cycle", "view", "urdf", "mjcf",
                              "study", "optimize"]
    for name, sub in commands.items():
        status, out, err = call(capsys, name, "--help")
        assert (status, err) == (0, ""), name
        assert out == sub.format_help() and out.startswith(f"usage: paminsa {name}")
        for action in sub._actions:  # every option and argument is listed
            assert all(opt in out for opt in action.option_strings), (name, action)


def test_the_package_imports_its_names_on_first_use():
    code = ("import sys, paminsa_pin as pp; assert 'numpy' not in sys.modules, 'numpy at import'; "
            "assert set(pp.__all__) <= set(dir(pp)) and set(pp.__all__) == set(pp._EXPORTS); "
            "values = {n: getattr(pp, n) for n in pp.__all__}; "
            "from paminsa_pin.robot import Paminsa; from paminsa_pin.balancing import balance; "
            "from paminsa_pin._version import read_version; "
            "assert values['Paminsa'] is Paminsa and values['balance'] is balance; "
            "assert values['__version__'] == read_version(); "
            "assert pp.geometry.NOMINAL_POSE is values['NOMINAL_POSE']; "
            "assert pp.trajectory is sys.modules['paminsa_pin.trajectory']; "
            "ns = {}; exec('from paminsa_pin import *', ns); assert set(pp.__all__) <= set(ns)\n"
            "try:\n    pp.no_such_name\nexcept AttributeError as exc:\n    print(exc)")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert (p.returncode, p.stdout, p.stderr) == (0, "module 'paminsa_pin' has no attribute 'no_such_name'\n", "")


def test_report_engines_option_names_the_report_engines():
    from paminsa_pin.report import ENGINES

    assert tuple(ENGINES) == cli.REPORT_ENGINES
    parser = cli.build_parser()
    assert parser.parse_args(["report", "--engines", "none"]).engines == ()
    assert parser.parse_args(["report", "--engines", "exudyn, mujoco"]).engines == ("exudyn", "mujoco")
    assert parser.parse_args(["report"]).engines is None  # every one installed
