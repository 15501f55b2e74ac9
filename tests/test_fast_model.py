"""The study's fast design path against the xacro route: the template model, the compiled radius.

paminsa_pin.fast_model builds the Pinocchio tree of a design from its topology's template (the
xacro expanded once per counterweight layout); it must be the xacro route's machine. Joint
placements, frame placements, frame inertias and position limits are compared bit for bit; the
joints' lumped inertias to 1e-15 relative (Pinocchio's URDF parser sums a joint's links in an
order of floating-point operations that the template does not replay: the two sums differ in
their last bit or two, ~2e-16 relative, see docs/design-cost.md); the machines' results and the study
metrics to 1e-12 relative (those last bits through a few thousand operations).
"""

from __future__ import annotations

import math
import pickle
import threading

import numpy as np
import pinocchio as pin
import pytest

from paminsa_pin import Paminsa, balance, dexterity
from paminsa_pin.exceptions import ParameterError, WorkspaceError
from paminsa_pin.fast_model import FastPaminsa, fast_robot, topology
from paminsa_pin.geometry import NOMINAL_POSE, actuation_jacobian, regular_mask, regular_region_poses
from paminsa_pin.parameters import INERTIAS, LENGTHS, MASSES, Counterweight, PaminsaParameters
from paminsa_pin.study import DesignSpace, evaluate
from paminsa_pin.study.boundary import regular_nominal_mask, singularity_free_radius
from paminsa_pin.study.metrics import DEFAULT_POSES, FIG3_PLANE, METRICS, _inverse_condition

INERTIA_RTOL = 1e-15  # the parser's lumping order (module doc)
RESULT_RTOL = 1e-12


def random_designs(n: int, seed: int) -> list[PaminsaParameters]:
    """n valid parameter sets: every length, mass and inertia scaled by U(0.7, 1.3), k in (1.5, 5),
    and per leg no counterweight, or one at joint 7, on B3 or on B8 (random mass and d), or the
    set balanced by paminsa_pin.balance at one of the three places."""
    rng = np.random.default_rng(seed)
    paper = PaminsaParameters.paper()
    out: list[PaminsaParameters] = []
    while len(out) < n:
        fields = {name: getattr(paper, name) * rng.uniform(0.7, 1.3) for name in (*LENGTHS, *MASSES, *INERTIAS)}
        fields["k"] = rng.uniform(1.5, 5.0)
        try:
            p = paper.replace(**fields)
            kind = rng.integers(4)
            if kind == 0:  # per-leg counterweights of any layout (every topology)
                cws = []
                for _ in range(3):
                    where = rng.integers(4)
                    cws.append(None if where == 0 else Counterweight(("joint7", "B3", "B8")[where - 1],
                                                                     rng.uniform(0.1, 3.0),
                                                                     0.0 if where == 1 else rng.uniform(0.01, 0.2)))
                p = p.replace(counterweights=tuple(cws))
            elif kind == 1:
                p = balance(p, "joint7")
            elif kind == 2:
                p = balance(p, ("B3", "B8")[rng.integers(2)], rng.uniform(0.02, 0.1))
        except ParameterError:  # R_pl >= R_b, or a balancing that needs a negative mass
            continue
        # a machine that assembles at H0 (else Paminsa refuses it) and covers some of the region
        if regular_mask(p, NOMINAL_POSE[None], 1e4, working_mode="any")[0] and regular_mask(p, SAMPLE, 1e4).sum() >= 5:
            out.append(p)
    return out


SAMPLE = DEFAULT_POSES.poses()[:200]
DESIGNS = random_designs(200, seed=20)


def _close(a: np.ndarray, b: np.ndarray, rtol: float) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return bool(np.all(np.abs(a - b) <= rtol * max(1.0, float(np.abs(b).max(initial=0.0)))))


def test_the_sample_covers_every_balancing_option_and_many_topologies():
    kinds = {c.location if c is not None else None for p in DESIGNS for c in p.counterweights}
    assert kinds == {None, "joint7", "B3", "B8"}
    assert len({topology(p) for p in DESIGNS}) >= 20


@pytest.mark.parametrize("chunk", range(4))
def test_fast_model_equals_the_xacro_route(chunk):
    """Placements, frames, limits bit for bit, lumped inertias to 1e-15, closures, index sets,
    and the machines' results (:func:`check_results`), on 200 random designs (50 per chunk)."""
    worst = 0.0
    rng = np.random.default_rng(chunk)
    for p in DESIGNS[chunk::4]:
        ref, fast = Paminsa(p), fast_robot(p)
        a, b = ref.model, fast.model
        assert (a.njoints, a.nframes, a.nbodies, a.nq, a.nv) == (b.njoints, b.nframes, b.nbodies, b.nq, b.nv)
        assert list(a.names) == list(b.names) and list(a.parents) == list(b.parents)
        for j in range(a.njoints):
            assert a.jointPlacements[j] == b.jointPlacements[j], a.names[j]
            ya, yb = a.inertias[j], b.inertias[j]
            assert ya.mass == yb.mass, a.names[j]
            scale = max(1.0, float(np.abs(ya.inertia).max()), float(np.abs(ya.lever).max()))
            err = max(float(np.abs(ya.lever - yb.lever).max()), float(np.abs(ya.inertia - yb.inertia).max())) / scale
            assert err <= INERTIA_RTOL, (a.names[j], err)
            worst = max(worst, err)
        for f in range(a.nframes):
            assert a.frames[f] == b.frames[f], a.frames[f].name  # name, parents, placement, inertia
        assert np.array_equal(a.lowerPositionLimit, b.lowerPositionLimit)
        assert np.array_equal(a.upperPositionLimit, b.upperPositionLimit)
        assert np.array_equal(a.gravity.vector, b.gravity.vector)
        for ca, cb in zip(ref.constraint_models, fast.constraint_models, strict=True):
            assert ca.name == cb.name and (ca.joint1_id, ca.joint2_id) == (cb.joint1_id, cb.joint2_id)
            assert ca.joint1_placement == cb.joint1_placement and ca.joint2_placement == cb.joint2_placement
        assert fast.closure_frames == ref.closure_frames and fast.motor_joints == ref.motor_joints
        assert fast.q_index == ref.q_index and np.array_equal(fast.actuated_v, ref.actuated_v)
        assert np.array_equal(fast.tree_map, ref.tree_map)
        assert fast.mobility == ref.mobility == 4
        assert fast.total_mass == pytest.approx(ref.total_mass, rel=1e-15)
        check_results(ref, fast, rng)
    assert worst < INERTIA_RTOL


def check_results(ref: Paminsa, fast: FastPaminsa, rng: np.random.Generator) -> None:
    """Statics, inverse dynamics (with closure forces), shaking wrench and the mass matrix at
    random poses: equal to 1e-12 relative."""
    poses = regular_region_poses(ref.params, 3, seed=int(rng.integers(1 << 30)))
    pd, pdd = rng.uniform(-0.3, 0.3, (3, 4)), rng.uniform(-1, 1, (3, 4))
    assert _close(fast.static_torques(poses), ref.static_torques(poses), RESULT_RTOL)
    ta, fa = ref.inverse_dynamics(poses, pd, pdd, return_forces=True)
    tb, fb = fast.inverse_dynamics(poses, pd, pdd, return_forces=True)
    assert _close(tb, ta, RESULT_RTOL) and _close(fb, fa, 1e-10)  # minimum-norm forces: an lstsq
    assert _close(fast.shaking_wrench(poses, pd, pdd), ref.shaking_wrench(poses, pd, pdd), RESULT_RTOL)
    q = ref.configuration(poses[0])
    assert np.array_equal(fast.configuration(poses[0]), q)
    Ma = pin.crba(ref.model, ref.model.createData(), q)
    Mb = pin.crba(fast.model, fast.model.createData(), q)
    assert _close(Mb, Ma, RESULT_RTOL)


def test_fast_machine_description_and_geometry_are_the_xacros_on_demand():
    p = DESIGNS[3]
    ref, fast = Paminsa(p), fast_robot(p)
    assert "description" not in fast._lazy  # not built until asked for
    assert fast.description == ref.description
    assert fast.visual_model.ngeoms == ref.visual_model.ngeoms
    for ga, gb in zip(ref.visual_model.geometryObjects, fast.visual_model.geometryObjects, strict=True):
        assert ga.name == gb.name and ga.placement == gb.placement and ga.parentJoint == gb.parentJoint
    assert fast.collision_model.ngeoms == ref.collision_model.ngeoms
    assert isinstance(fast, Paminsa) and isinstance(fast, FastPaminsa)


def test_fast_machine_pickles_and_is_shared_by_threads():
    p = DESIGNS[5]
    fast = fast_robot(p)
    back = pickle.loads(pickle.dumps(fast))
    assert isinstance(back, FastPaminsa) and back.params == p and back.max_condition == fast.max_condition
    assert back.model == fast.model  # the same template route: bit for bit
    poses = regular_region_poses(p, 40, seed=2)
    expected = fast.static_torques(poses)
    results, errors = {}, []

    def work(i):
        try:
            for _ in range(5):
                results[i] = fast.static_torques(poses)
                _ = fast.description  # the lazy build under a lock
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert all(np.array_equal(r, expected) for r in results.values())


def test_fast_machine_refuses_bad_input_like_paminsa():
    folded = PaminsaParameters.paper().replace(l_B3=0.15)  # |P8P5| at H0 below l_B4 − l_B8: no assembly
    with pytest.raises(WorkspaceError) as ref:
        Paminsa(folded)
    with pytest.raises(WorkspaceError) as fast:
        fast_robot(folded)
    assert str(fast.value) == str(ref.value)
    with pytest.raises(TypeError, match="PaminsaParameters"):
        fast_robot({"k": 3.0})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="max_condition"):
        fast_robot(PaminsaParameters.paper(), max_condition=math.nan)


# ---------------------------------------------------------------------------- the radius
@pytest.mark.parametrize("chunk", range(4))
def test_refined_radius_equals_the_ray_by_ray_route(chunk):
    """The refined route (a quarter of the rays first, 16 mm march) against the compiled route
    (the 360 rays and 4 mm march of the original), 200 designs: the same radius to 1e-7 m."""
    positive = 0
    for p in DESIGNS[chunk::4]:
        a = singularity_free_radius(p, 1e4, *FIG3_PLANE, method="refined")
        b = singularity_free_radius(p, 1e4, *FIG3_PLANE, method="compiled")
        assert abs(a - b) <= 1e-7, (p, a, b)
        positive += a > 0  # 0: the Fig.-3 plane's centre itself is singular or unreachable
    assert positive >= 40


def test_compiled_radius_equals_the_vectorized_route():
    """The compiled loop against the original numpy route (the same rays, march and bisection):
    equal to 1e-12 m on 16 designs (only a pose whose condition number is within round-off of
    the bound could be decided differently)."""
    for p in DESIGNS[:16]:
        a = singularity_free_radius(p, 1e4, *FIG3_PLANE, method="compiled")
        b = singularity_free_radius(p, 1e4, *FIG3_PLANE, method="vectorized")
        assert abs(a - b) <= 1e-12, (a, b)


def test_compiled_coverage_mask_is_regular_mask():
    """The study's compiled test of a pose against geometry.regular_mask (nominal mode): the same
    decision for every pose of the pose sample and of a box four times wider (θ up to ±92°, past
    the planar singularity, legs folded and stretched), 200 designs; the actuation Jacobians it
    returns and the κ⁻¹ the study's GCI takes from them are the geometry's and dexterity's, bit
    for bit."""
    rng = np.random.default_rng(3)
    wide = np.column_stack([rng.uniform(-0.4, 0.4, 2000), rng.uniform(-0.4, 0.4, 2000),
                            rng.uniform(-1.6, 1.6, 2000), rng.uniform(-0.9, 0.0, 2000)])
    inside = 0
    for p in DESIGNS:
        for poses in (DEFAULT_POSES.poses(), wide):
            mask, J_a = regular_nominal_mask(p, poses, 1e4, jacobians=True)
            assert np.array_equal(mask, regular_mask(p, poses, 1e4, working_mode="nominal"))
            assert np.array_equal(J_a, actuation_jacobian(p, poses[mask]))  # the study's GCI reuses them
            inside += mask.sum()
        robot = fast_robot(p)
        assert np.array_equal(_inverse_condition(J_a, p), dexterity.inverse_condition(robot, wide[mask]))
    assert 0.2 < inside / (len(DESIGNS) * 3000) < 0.95  # both outcomes well represented
    with pytest.raises(ValueError, match="shape"):
        regular_nominal_mask(DESIGNS[0], np.zeros((3, 3)), 1e4)


def test_radius_methods_are_checked():
    with pytest.raises(ValueError, match="method"):
        singularity_free_radius(PaminsaParameters.paper(), 1e4, method="fast")


# ---------------------------------------------------------------------------- the metrics
def test_study_metrics_of_the_fast_path_equal_the_xacro_routes():
    """evaluate(fast=True) against evaluate(fast=False) (xacro model, vectorized radius): every
    metric of 24 designs of every balancing option equal to 1e-12 relative, the radius to 1e-7 m."""
    space = DesignSpace(ranges={"k": (1.8, 4.5), "l_B4": (0.5, 0.75), "R_pl": (0.07, 0.13), "m_pl": (1.0, 5.0)},
                        choices={"balance": ["none", "joint7", "B3:0.05", "B8:0.03"]})
    rows = 0
    for design in space.sample(24, method="random", seed=11):
        a, b = evaluate(design), evaluate(design, fast=False)
        assert (a["design_id"], a["status"]) == (b["design_id"], b["status"])
        if a["status"] != "ok":
            continue
        rows += 1
        for name in METRICS:
            if name == "evaluation_s":
                continue
            tol = 1e-7 if name == "singularity_free_radius" else RESULT_RTOL * max(1.0, abs(b[name]))
            assert abs(a[name] - b[name]) <= tol, (name, a[name], b[name])
    assert rows >= 18
