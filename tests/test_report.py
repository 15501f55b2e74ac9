"""``paminsa report`` (the main job) into a temporary folder: every promised file exists and is
non-empty, the PNGs decode, and the report's numbers equal the API's."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import paminsa_pin as pp
from paminsa_pin.paper import PaperModel


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    proc = subprocess.run([sys.executable, "-m", "paminsa_pin.cli", "report", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "report.json").read_text())


def test_files(report):
    out, numbers = report
    promised = ["report.md", "report.json", "fig3_unbalanced.png", "fig3_balanced.png", "fig6_7_dynamics.png",
                "animation.html"]
    try:
        import mujoco  # noqa: F401

        promised.append("mujoco_validation.png")
    except ImportError:
        pass
    for name in promised:
        assert (out / name).stat().st_size > 0, name
        if name.endswith(".png"):
            with Image.open(out / name) as im:
                im.load()
                assert im.size[0] > 200 and im.size[1] > 200
    md = (out / "report.md").read_text()
    for name in promised[2:]:
        assert name in md


def test_numbers_equal_the_api(report, robot):
    _, n = report
    assert n["model"] == robot.summary()
    S = np.array(n["inverse_geometry"]["S"]["pose"])
    assert np.allclose(n["inverse_geometry"]["S"]["q_a"], robot.inverse_geometry(S), rtol=0, atol=1e-15)
    assert np.allclose(n["statics"]["S"]["pinocchio"], robot.static_torques(S), rtol=1e-14)
    assert np.allclose(n["statics"]["S"]["paper"], PaperModel(robot.params).static_torques(S), rtol=1e-14)
    b = pp.balance(robot.params, "joint7")
    assert n["balancing"]["joint7"]["mass_per_leg_kg"] == pytest.approx(b.counterweights[0].mass, rel=1e-15)
    assert n["balancing"]["joint7"]["M4_force_N"] == pytest.approx(308.618, abs=5e-4)
    traj = pp.trajectory.paper_like(robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert np.allclose(n["dynamics"]["peak_abs_effort"], np.abs(tau).max(0), rtol=1e-12)
    assert n["dynamics"]["rel_diff_paper_corrected"] < 1e-8
    assert n["replay"]["max_abs_q_a_error"] < 1e-6
