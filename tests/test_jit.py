"""The kernels interpreted (``paminsa_pin._jit.interpret``, a one-pose command's process) are the
compiled ones, bit for bit: the same closed forms, tree states, efforts and pose dynamics over
random poses, the same words for the same bad poses, and the one-pose commands' output identical
to the compiled in-process run's.

The interpreted side runs in a subprocess (the choice is made once per process)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import paminsa_pin as pp
from paminsa_pin import _jit, _kernel
from paminsa_pin.cli import main
from paminsa_pin.geometry import kernel_parameters, regular_region_poses
from paminsa_pin.simulation import pose_accelerations

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
N = 120


def _inputs(params) -> dict[str, np.ndarray]:
    """Random poses of the regular region, rates, and a few poses the kernel flags (on the axis,
    unassemblable, NaN, beyond the singularity)."""
    rng = np.random.default_rng(7)
    poses = regular_region_poses(params, N, seed=11)
    bad = np.array([[0.0, 0.0, 0.0, -1.2], [0.315, 0.0, np.pi / 3, -0.3], [np.nan, 0.0, 0.0, -0.3],
                    [0.0, 0.0, 1.28, -0.3]])
    return {"poses": poses, "flagged": bad, "pd": rng.normal(0, 0.3, (N, 4)), "pdd": rng.normal(0, 1.0, (N, 4)),
            "tau": rng.normal(0, 5.0, (N, 4))}


def _outputs(robot, x: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """What the kernels give for the inputs: every array of the closed forms and tree states (the
    flagged poses included), the efforts (batch and one sample per call) and the pose dynamics."""
    par = kernel_parameters(robot.params)
    out: dict[str, np.ndarray] = {}
    for name, poses, pd, pdd in (("ok", x["poses"], x["pd"], x["pdd"]),
                                 ("flagged", x["flagged"], x["pd"][:4], x["pdd"][:4])):
        status, *arrays = _kernel.tree_states(par, robot.max_condition, robot.tree_map, poses, pd, pdd)
        out[f"{name}_status"] = np.array(status)
        out.update({f"{name}_{i}": a for i, a in enumerate(arrays)})
    out["static"] = robot.static_torques(x["poses"])
    out["dynamic"] = robot.inverse_dynamics(x["poses"], x["pd"], x["pdd"])
    few = list(zip(x["poses"][:10], x["pd"], x["pdd"], x["tau"]))
    out["dynamic_one"] = np.array([robot.inverse_dynamics(p, v, a) for p, v, a, _ in few])
    out["pose_ddot"] = np.array([pose_accelerations(robot, p, v, t) for p, v, _, t in few])
    return out


def test_interpreted_kernels_are_the_compiled_ones_bit_for_bit(tmp_path):
    assert not _jit.interpreted()  # this process compiles
    robot = pp.Paminsa()
    x = _inputs(robot.params)
    np.savez(tmp_path / "in.npz", **x)
    script = textwrap.dedent(f"""
        import sys
        import numpy as np
        from paminsa_pin import _jit
        assert _jit.interpret()
        import paminsa_pin as pp
        from tests.test_jit import _outputs
        x = dict(np.load({str(tmp_path / "in.npz")!r}))
        np.savez({str(tmp_path / "out.npz")!r}, **_outputs(pp.Paminsa(), x))
        assert _jit.interpreted() and "numba" not in sys.modules
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=ENV, cwd=ROOT,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stderr == ""  # no floating-point warning (the flagged poses divide by zero)
    interpreted = dict(np.load(tmp_path / "out.npz"))
    compiled = _outputs(robot, x)
    assert interpreted.keys() == compiled.keys()
    for key, value in compiled.items():
        assert value.shape == interpreted[key].shape, key
        assert np.array_equal(value, interpreted[key], equal_nan=True), key  # bit for bit (NaN where NaN)
    assert int(compiled["flagged_status"]) & (_kernel.NONFINITE | _kernel.UNASSEMBLED)


ONE_POSE_RUNS = [
    ["statics", "0.05", "-0.03", "60deg", "-300mm"],
    ["statics", "0.05", "-0.03", "60deg", "-300mm", "--json"],
    ["statics", "0.05", "-0.03", "60deg", "-300mm", "--payload-mass", "2", "--payload-offset", "0", "0.01", "0.05"],
    ["statics", "0.315", "0", "60deg", "-0.3", "--working-mode", "any", "--json"],
    ["statics", "0.315", "0", "60deg", "-0.3"],  # another working mode: exit 1
    ["statics", "0", "0", "73.39deg", "-0.3"],  # ill-conditioned: exit 1
    ["ik", "0", "0", "0", "-1.2"],  # a leg cannot assemble: exit 1
    ["ik", "0.02", "0.01", "-0.4", "-0.35", "--json"],
]


@pytest.mark.parametrize("args", ONE_POSE_RUNS, ids=" ".join)
def test_a_one_pose_command_says_what_the_compiled_kernels_say(args, capsys):
    """The console script's process (interpreted kernels, no numba) and ``cli.main`` in this one
    (compiled): the same status, output and error, character for character."""
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "paminsa_pin", *args], capture_output=True,
                       text=True, env=ENV, timeout=300)
    imports = [line for line in p.stderr.splitlines() if line.startswith("import time:")]
    err = "".join(line + "\n" for line in p.stderr.splitlines() if not line.startswith("import time:"))
    status = main(list(args))
    here = capsys.readouterr()
    assert (p.returncode, p.stdout, err) == (status, here.out, here.err)
    names = {line.rsplit("|", 1)[1].strip().split(".")[0] for line in imports}
    assert "numba" not in names and "scipy" not in names
    if "--json" in args:
        json.loads(p.stdout)
