"""The model core shared by many callers: no import cycle, one workspace per thread, pickling,
the loop routes behind one interface."""

from __future__ import annotations

import ast
import pickle
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from conftest import S, random_rates

import paminsa_pin as pp
from paminsa_pin import routes
from paminsa_pin.model import PaminsaModel

PACKAGE = Path(pp.__file__).resolve().parent


# ---------------------------------------------------------------------- import graph
def _runtime_imports(path: Path, module: str) -> set[str]:
    """The package modules a module imports at run time (outside ``if TYPE_CHECKING:`` blocks)."""
    tree = ast.parse(path.read_text())
    package = module.rsplit(".", 1)[0] if path.name != "__init__.py" else module
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                for orelse in child.orelse:
                    visit(orelse)
                continue
            if isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                names = [f"{target}.{a.name}" for a in child.names]
                for name in [target, *names]:
                    if name.startswith("paminsa_pin") and _module_path(name):
                        found.add(name)
            elif isinstance(child, ast.Import):
                found.update(a.name for a in child.names if a.name.startswith("paminsa_pin") and _module_path(a.name))
            visit(child)

    visit(tree)
    found.discard(module)
    return found


def _module_path(name: str) -> Path | None:
    parts = name.split(".")[1:]
    if not parts:
        return PACKAGE / "__init__.py"
    rel = Path(*parts)
    for candidate in (PACKAGE / rel.with_suffix(".py"), PACKAGE / rel / "__init__.py"):
        if candidate.exists():
            return candidate
    return None


def _import_graph() -> dict[str, set[str]]:
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        module = ".".join(parts)
        graph[module] = _runtime_imports(path, module)
    return graph


def test_import_graph_has_no_cycle():
    graph = _import_graph()
    # a package depends on its __init__ only through its children: drop parent-package edges
    graph = {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in graph.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                cycle = [*stack[stack.index(d):], d]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if d not in state:
                dfs(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            dfs(m)


def test_the_graph_sees_imports():
    """The walker finds relative, absolute and nested imports, and skips TYPE_CHECKING blocks."""
    graph = _import_graph()
    assert "paminsa_pin.closures" in graph["paminsa_pin.model"]
    assert "paminsa_pin.model" in graph["paminsa_pin.robot"]
    assert "paminsa_pin.model" not in graph["paminsa_pin.statics"]  # annotation-only import
    assert "paminsa_pin.geometry" in graph["paminsa_pin.paper.model"]  # two-dot relative import


def test_model_imports_no_algorithm():
    algorithms = {"kinematics", "routes", "loop_rates", "statics", "dynamics", "simulation", "robot", "maps"}
    deps = {d.split(".")[1] for d in _import_graph()["paminsa_pin.model"]}
    assert not deps & algorithms, deps & algorithms


# ---------------------------------------------------------------------- threads
def _calls(robot, poses, rates):
    """The work each thread does: (name, callable) pairs over both routes."""
    pd, pdd = rates
    out = []
    for method in routes.METHODS:
        out.append((f"static_torques/{method}", lambda i, m=method: robot.static_torques(poses[i], method=m)))
        out.append((f"inverse_dynamics/{method}",
                    lambda i, m=method: robot.inverse_dynamics(poses[i], pd[i], pdd[i], method=m)))
        out.append((f"state/{method}", lambda i, m=method: np.concatenate(robot.state(poses[i], pd[i], pdd[i],
                                                                                     method=m))))
    qa = robot.inverse_geometry(poses)
    out.append(("forward_geometry", lambda i: robot.forward_geometry(qa[i], near=poses[i])))
    return out


def test_one_robot_many_threads(robot, random_poses):
    n = 40
    poses = random_poses[:n]
    rates = random_rates(n, seed=3)
    calls = _calls(robot, poses, rates)
    expected = {(name, i): f(i) for name, f in calls for i in range(n)}
    results: dict = {}
    errors: list = []

    def work(t: int) -> None:
        try:
            for j in np.random.default_rng(t).permutation(len(calls) * n):  # every thread its own order
                name, f = calls[j // n]
                i = j % n
                results[(t, name, i)] = f(i)
        except Exception as exc:
            errors.append(exc)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=work, args=(t,)) for t in range(8)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    finally:
        sys.setswitchinterval(old)
    assert not errors, errors[:3]
    assert len(results) == 8 * len(expected) >= 2000
    worst = max(np.abs(results[key] - expected[key[1:]]).max() / max(1.0, np.abs(expected[key[1:]]).max())
                for key in results)
    assert worst <= 1e-12


def test_threads_get_their_own_workspace(robot):
    seen = []
    barrier = threading.Barrier(2)

    def grab():
        barrier.wait()
        seen.append(robot.default_workspace())

    threads = [threading.Thread(target=grab) for _ in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert seen[0] is not seen[1]
    assert robot.default_workspace() is robot.default_workspace()  # reused within a thread


# ---------------------------------------------------------------------- pickling
PAPER = pp.PaminsaParameters.paper()


@pytest.mark.parametrize("machine", [PAPER, pp.balance(PAPER, "B3", 0.05)], ids=["paper", "balanced"])
def test_pickle_round_trip(machine, random_poses):
    robot = pp.Paminsa(machine, max_condition=5e3)
    back = pickle.loads(pickle.dumps(robot))
    assert isinstance(back, pp.Paminsa) and back.params == machine and back.max_condition == 5e3
    poses = random_poses[:50]
    pd, pdd = random_rates(50, seed=9)
    assert np.array_equal(back.static_torques(poses), robot.static_torques(poses))
    assert np.array_equal(back.inverse_dynamics(poses, pd, pdd), robot.inverse_dynamics(poses, pd, pdd))
    assert np.array_equal(back.inverse_dynamics(poses, pd, pdd, method="constraints"),
                          robot.inverse_dynamics(poses, pd, pdd, method="constraints"))
    assert back.summary() == robot.summary()


def test_pickle_keeps_the_class():
    model = PaminsaModel()
    back = pickle.loads(pickle.dumps(model))
    assert type(back) is PaminsaModel and back.params == model.params


# ---------------------------------------------------------------------- the route interface
def test_routes_share_one_interface(robot, random_poses):
    pd, pdd = random_rates(len(random_poses), seed=21)
    states = {m: routes.route(m).states(robot, random_poses, pd, pdd) for m in routes.METHODS}
    ref = states["closed_form"]
    for m, s in states.items():
        assert isinstance(s, routes.LoopState)
        assert s.E.shape == (len(random_poses), robot.nv, 4)
        assert np.abs(s.E - ref.E).max() <= 1e-12, m
        assert np.abs(s.v - ref.v).max() <= 1e-12, m
        assert np.abs(s.a - ref.a).max() <= 1e-10 * max(1.0, np.abs(ref.a).max()), m
        assert np.array_equal(s.E[:, robot.actuated_v], np.broadcast_to(np.eye(4), (len(random_poses), 4, 4)))


def test_unknown_route():
    with pytest.raises(ValueError, match=r"method must be one of \('closed_form', 'constraints'\), got 'fast'"):
        routes.route("fast")
    with pytest.raises(ValueError, match="method must be one of"):
        pp.Paminsa().static_torques(S, method="fast")


def test_explicit_signatures():
    """The Paminsa methods show their keywords to help() and IDEs (no **kwargs pass-through)."""
    import inspect

    for name in ("forward_geometry", "state", "static_torques", "inverse_dynamics", "static_torque_contributions"):
        params = inspect.signature(getattr(pp.Paminsa, name)).parameters
        assert not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()), name
        assert "working_mode" in params, name
    assert {"method", "return_forces", "ws"} <= set(inspect.signature(pp.Paminsa.inverse_dynamics).parameters)
    assert "tol" in inspect.signature(pp.Paminsa.forward_geometry).parameters


def test_a_third_route_is_one_class(robot, monkeypatch):
    """A route registered in ROUTES serves state, statics and dynamics with no other edit."""
    calls = []

    class Recording(routes.ConstraintRoute):
        name = "recording"

        def states(self, *args, **kwargs):
            calls.append(args[1].shape)
            return super().states(*args, **kwargs)

    monkeypatch.setitem(routes.ROUTES, "recording", Recording())
    pd, pdd = np.array([0.1, 0.0, 0.2, 0.05]), np.array([0.0, 0.3, 0.0, 0.1])
    ref = robot.inverse_dynamics(S, pd, pdd)
    assert np.abs(robot.inverse_dynamics(S, pd, pdd, method="recording") - ref).max() <= 1e-12 * np.abs(ref).max()
    assert np.abs(robot.static_torques(S, method="recording") - robot.static_torques(S)).max() <= 1e-10
    assert np.abs(robot.state(S, pd, pdd, method="recording")[1] - robot.state(S, pd, pdd)[1]).max() <= 1e-12
    assert calls == [(1, 4)] * 3
