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


def test_a_kernel_is_compiled_once_for_writable_and_read_only_inputs():
    """A fresh process runs the package on writable inputs, then on the same inputs read-only
    (and the converse): every kernel has one machine code (one signature), the second round
    compiles nothing nor takes numba's slow path (the first call of a new type mix), and the
    results are the same bits."""
    script = textwrap.dedent("""
        import json
        import numpy as np
        import paminsa_pin as pp
        from paminsa_pin import _kernel, _pose_kernel, _tree_kernel
        from paminsa_pin.geometry import regular_region_poses
        from paminsa_pin.study import boundary

        kernels = {f"{m.__name__}.{n}": f for m in (_kernel, _pose_kernel, _tree_kernel, boundary)
                   for n, f in vars(m).items() if hasattr(f, "signatures")}
        robot = pp.Paminsa()
        poses = regular_region_poses(robot.params, 6, seed=5)
        rng = np.random.default_rng(2)
        pd, pdd = rng.normal(0, 0.2, (6, 4)), rng.normal(0, 0.5, (6, 4))

        def frozen(a):
            a = a.copy()
            a.flags.writeable = False
            return a

        def run(p, v, a):
            q, qd = robot.state(p[0], v[0])[:2]
            tau = robot.static_torques(p[0])
            sim = pp.simulate(robot, lambda t, state: tau, (q, qd), 0.004, 0.002)  # a stage at a time
            ts = np.linspace(0.0, 0.004, 4)
            looped = pp.simulate(robot, np.tile(tau, (4, 1)), (q, qd), 0.004, 0.002, effort_times=ts)  # one loop
            return [robot.inverse_dynamics(p, v, a), robot.inverse_dynamics(p[0], v[0], a[0]),
                    robot.static_torques(p), robot.static_torques(p[1]), robot.inverse_geometry(p),
                    robot.configuration(p), boundary.regular_nominal_mask(robot.params, p, 1e4).astype(float),
                    sim.q, looped.q]

        slow = []
        def counting(name, original):
            def call(*args):
                slow.append(name)
                return original(*args)
            return call

        first = run(poses, pd, pdd) + run(frozen(poses), frozen(pd), frozen(pdd))
        for name, f in kernels.items():
            f._compile_for_args = counting(name, f._compile_for_args)
        second = run(frozen(poses), frozen(pd), frozen(pdd)) + run(poses, pd, pdd)
        same = all(np.array_equal(x, y) for x, y in zip(first, second[len(second) // 2:] + second[:len(second) // 2]))
        print(json.dumps({"signatures": {n: len(f.signatures) for n, f in kernels.items()}, "slow": slow,
                          "same": same}))
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=ENV, cwd=ROOT,
                       timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    out = json.loads(p.stdout)
    counts = out["signatures"]
    assert {n for n, c in counts.items() if c > 1} == set()
    # the functions called from Python (those they call are linked into them, and show no
    # signature of their own when loaded from the cache)
    assert {n for n, c in counts.items() if c == 1} >= {
        "paminsa_pin._kernel.tree_states", "paminsa_pin._kernel.sample_state", "paminsa_pin._kernel.project",
        "paminsa_pin._kernel.configurations", "paminsa_pin._kernel.closed_forms", "paminsa_pin._pose_kernel.pose_stage",
        "paminsa_pin._pose_kernel.pose_run", "paminsa_pin.study.boundary._inside_batch"}
    assert out["slow"] == [] and out["same"]


def test_read_only_typing_is_checked_by_the_compiler():
    """``jit`` types the arrays a function does not declare in ``writes=`` read-only: writing one
    does not compile; declared, it does and writes; a writable and a read-only input share one
    machine code; a name that is not a parameter is refused when the function is defined."""
    import numba

    @_jit.jit
    def undeclared(a, b):
        a[0] = b[0]

    @_jit.jit(writes=("a",))
    def declared(a, b):
        a[0] = b[0]
        return b[0]

    with pytest.raises(numba.core.errors.TypingError, match="readonly"):
        undeclared(np.zeros(1), np.ones(1))
    a, b = np.zeros(1), np.full(1, 3.0)
    frozen = b.copy()
    frozen.flags.writeable = False
    assert declared(a, b) == 3.0 and a[0] == 3.0
    assert declared(a, frozen) == 3.0
    assert len(declared.signatures) == 1
    assert declared.signatures[0][0].mutable and not declared.signatures[0][1].mutable
    with pytest.raises(TypeError, match=r"no parameter \['c'\]"):
        _jit.jit(writes=("c",))(lambda a, b: None)


def test_a_constant_argument_does_not_specialise_the_function_it_is_given_to():
    """One compiled function calling another with constants (True, False, 3) compiles the callee
    once, for the constants' types."""

    @_jit.jit
    def inner(x, flag, n):
        return x * n if flag else x

    @_jit.jit
    def outer(x):
        return inner(x, True, 3) + inner(x, False, 2) + inner(x, x > 0, 1)

    assert outer(2.0) == 6.0 + 2.0 + 2.0
    assert [str(t) for t in inner.signatures[0]] == ["float64", "bool", "int64"]
    assert len(inner.signatures) == 1


STALE_PROBE = textwrap.dedent("""
    import numpy as np, pinocchio as pin
    from paminsa_pin import _kernel, _pose_kernel, _tree_kernel
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelPZ(), pin.SE3.Identity(), "z")
    m.appendBodyToJoint(j, pin.Inertia(2.0, np.array([0.1, 0.0, 0.3]), 0.01 * np.eye(3)), pin.SE3.Identity())
    qmap = np.zeros((1, 7))
    qmap[:, [0, 2]] = -1  # the joint has no source: K = 0
    work, scratch = np.zeros(_kernel.work_size(1)), np.zeros(_tree_kernel.scratch_size(2))
    z = np.zeros(9)
    _, V = _pose_kernel._pose_dynamics(qmap, _tree_kernel.pack_tree(m), z[:4], work, scratch, z[:4], z[:4], z, z.copy())
    print(V, _pose_kernel._pose_dynamics.stats.cache_hits.most_common(1))
""")


def test_an_edit_of_a_callees_module_recompiles_its_callers(tmp_path):
    """numba keys a cached function on its own file, but its machine code holds its callees from
    other modules: in a copy of the package, the pose dynamics (``_pose_kernel``) must run the
    edited ``_tree_kernel`` after that module alone changed, not its stale cached code."""
    import shutil

    pkg = tmp_path / "pkg"
    shutil.copytree(ROOT / "paminsa_pin", pkg / "paminsa_pin", ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(pkg), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}

    def run() -> tuple[float, str]:
        out = subprocess.run([sys.executable, "-c", STALE_PROBE], env=env, cwd=tmp_path, capture_output=True,
                             text=True, timeout=600)
        assert out.returncode == 0, out.stderr
        value, hits = out.stdout.split(" ", 1)
        return float(value), hits.strip()

    first, hits = run()
    assert first == pytest.approx(2.0 * 9.81 * 0.3, rel=1e-15) and hits == "[]"  # −m g · c, compiled afresh
    again, hits = run()
    assert again == first and hits != "[]"  # from the cache
    callee = pkg / "paminsa_pin" / "_tree_kernel.py"
    text = callee.read_text()
    assert text.endswith("    return V\n")
    callee.write_text(text[: -len("    return V\n")] + "    return V + 1.0\n")
    edited, _ = run()
    assert edited == first + 1.0


def test_the_cache_key_covers_every_module_with_compiled_functions():
    package = ROOT / "paminsa_pin"
    compiled = {p.relative_to(package).as_posix() for p in package.rglob("*.py")
                if any(line.startswith("@_jit") for line in p.read_text().splitlines())}
    assert compiled and compiled | {"_jit.py"} == set(_jit.KERNEL_MODULES)
    stamp = _kernel.closed_forms._cache._cache_file._source_stamp
    assert stamp[1] == _jit.sources_digest() and len(stamp[1]) == 64
