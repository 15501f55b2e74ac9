"""The ``paminsa`` command through a subprocess: happy paths (JSON checked against the API) and
every bad-input class with its exit status and one-line message."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import paminsa_pin as pp
from paminsa_pin.cli import parse_pose, parse_quantity
from paminsa_pin.paper import PaperModel

S_ARGS = ["0.05", "-0.03", "60deg", "-300mm"]
S = np.array([0.05, -0.03, np.pi / 3, -0.3])


def run(*args, check_status=0):
    proc = subprocess.run([sys.executable, "-m", "paminsa_pin.cli", *args], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == check_status, proc.stderr
    return proc


def run_json(*args):
    return json.loads(run(*args, "--json").stdout)


def test_units_parsing():
    assert parse_quantity("60deg", "angle") == pytest.approx(np.pi / 3)
    assert parse_quantity("-300mm", "length") == pytest.approx(-0.3)
    assert parse_quantity("1.5e-1", "length") == 0.15
    assert np.allclose(parse_pose(S_ARGS), S)


def test_ik(robot):
    out = run_json("ik", *S_ARGS)
    assert np.allclose(out["q_a"], robot.inverse_geometry(S), rtol=0, atol=1e-15)


def test_statics(robot):
    out = run_json("statics", *S_ARGS)
    assert np.allclose(out["static_torques"], robot.static_torques(S), rtol=1e-14)
    assert np.allclose(out["paper_static_torques"], PaperModel(robot.params).static_torques(S), rtol=1e-14)
    heavy = run_json("statics", *S_ARGS, "--payload-mass", "5")
    assert np.allclose(heavy["static_torques"], robot.static_torques(S, payload=pp.Payload(mass=5.0)), rtol=1e-14)


def test_balance(tmp_path):
    path = tmp_path / "balanced.toml"
    out = run_json("balance", "--option", "B3", "--d", "0.05", "--out", str(path))
    ref = pp.balance(pp.PaminsaParameters.paper(), "B3", 0.05)
    assert out["mass_per_leg"] == pytest.approx(ref.counterweights[0].mass, rel=1e-15)
    assert out["max_abs_tau_M1_M3"] < 1e-9
    assert pp.PaminsaParameters.from_toml(path) == ref
    # the written file drives the other subcommands
    again = run_json("statics", *S_ARGS, "--params", str(path))
    assert np.abs(again["static_torques"][:3]).max() < 1e-9


def test_dynamics(robot, tmp_path):
    wp = tmp_path / "wp.csv"
    wp.write_text("x,y,theta,z\n0,0,0,-0.3\n0.05,-0.03,1.0,-0.35\n")
    out_csv = tmp_path / "eff.csv"
    out = run_json("dynamics", "--trajectory", str(wp), "--out", str(out_csv))
    traj = pp.trajectory.load_waypoints(wp, robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert out["samples"] == len(traj)
    assert np.allclose(out["peak_abs_effort"], np.abs(tau).max(0), rtol=1e-12)
    assert out["paper_rel_diff"] < 1e-8
    data = np.loadtxt(out_csv, delimiter=",", skiprows=1)
    assert data.shape == (len(traj), 9)


def test_urdf(tmp_path):
    run("urdf", "--out", str(tmp_path))
    from paminsa_pin.description import PAPER_SIDECAR, PAPER_URDF

    assert (tmp_path / "paminsa.urdf").read_text() == PAPER_URDF.read_text()
    assert (tmp_path / "paminsa.yaml").read_text() == PAPER_SIDECAR.read_text()


def test_mjcf(tmp_path):
    from paminsa_pin.export import to_mjcf

    path = tmp_path / "paminsa.xml"
    run("mjcf", "--out", str(path))
    assert path.read_text() == to_mjcf()
    mujoco = pytest.importorskip("mujoco", reason="MuJoCo extra not installed")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nu == 4 and model.neq == 11


def test_view_html(tmp_path):
    page = tmp_path / "view.html"
    run("view", "--pose", *S_ARGS, "--html", str(page))
    assert page.stat().st_size > 10_000


@pytest.mark.parametrize(
    "args,status,message",
    [
        (["ik", "0", "0", "0", "-1.2"], 1, "leg 1 cannot assemble"),
        (["statics", "0", "0", "73.39deg", "-0.3"], 1, "condition number"),
        (["ik", "0", "0", "abc", "-0.3"], 2, "cannot read 'abc' as a angle"),
        (["ik", "0", "0", "0", "-0.3m2"], 2, "cannot read"),
        (["ik", "0", "0", "0", "nan"], 2, "cannot read"),
        (["ik", "0", "0", "0"], 2, "usage error"),
        (["frobnicate"], 2, "invalid choice"),
        (["balance", "--option", "B3"], 1, "needs a distance d > 0"),
        (["dynamics", "--trajectory", "/nonexistent/waypoints.csv"], 2, "cannot access /nonexistent/waypoints.csv"),
        (["urdf", "--out", "/proc/no/such/folder"], 2, "cannot access"),
        (["statics", "0", "0", "0", "-0.3", "--payload-mass", "-1"], 2, "payload mass must be >= 0 kg"),
    ],
)
def test_bad_input(args, status, message):
    proc = run(*args, check_status=status)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr


def test_bad_parameter_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry]\nk = 0.5\n")
    proc = run("ik", *S_ARGS, "--params", str(bad), check_status=1)
    assert "k must be > 1" in proc.stderr
    bad.write_text("[geometry]\nwheel = 3\n")
    assert "unknown key" in run("ik", *S_ARGS, "--params", str(bad), check_status=1).stderr
    assert "cannot read parameter file" in run("ik", *S_ARGS, "--params", str(tmp_path / "none.toml"),
                                               check_status=1).stderr
