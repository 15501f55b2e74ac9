"""Design optimisation: the Pareto front of a design space found by NSGA-II / NSGA-III on Dask::

    from paminsa_pin import study
    space = study.DesignSpace(ranges={"k": (2.5, 4.0)}, choices={"balance": ["none", "joint7"]})
    result = study.optimize(space, ["peak_dynamic_torque", "moving_mass"],
                            constraints={"max_static_torque": ("<=", 1e-6)}, population=16, generations=10)
    result.front            # the feasible non-dominated designs (rows of result.table)

pymoo's algorithm is driven through its ask/tell interface: it asks for a generation, the
designs are evaluated by :func:`~paminsa_pin.study.runner.evaluate_missing` (the submission of
:func:`~paminsa_pin.study.run`: in-process, the embedded cluster, an address or a Client), and it
is told their objectives and constraints **in the order it asked**, whatever order they arrived
in. Its random state is its own (``seed``), so the same seed asks for the same designs and gets
the same answers on any scheduler: the run is deterministic bit for bit. With ``out=`` every row
is stored (keyed by ``design_id``) as it arrives; a rerun replays the optimiser against the store
and evaluates only what it does not hold, so a run killed at any moment ends, when rerun, with
the front of an uninterrupted one.

Encoding: a range is a float gene in [low, high]; a choice of m values a gene in [0, m] that a
repair sets to the middle ⌊u⌋ + ½ of its cell after every crossover and mutation (the design takes
value ⌊u⌋), so that each genome stands for one exact, hashable design.

Objectives and constraints compare with the tolerances of :mod:`~paminsa_pin.study.pareto`
(round-off is not a difference). A design that is ``invalid`` or ``failed`` is infeasible, with
a violation larger than any constraint's.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from . import design as _design
from . import pareto
from .metrics import DEFAULT_POSES, METRICS, PoseSample
from .runner import _check_count, check_scheduler, client_for, evaluate_missing
from .space import DesignSpace
from .store import ResultStore, to_frame

ALGORITHMS = ("nsga2", "nsga3")
#: the constraint violation of a design that could not be evaluated (invalid or failed)
FAILED_VIOLATION = 1e12
#: what a reference point is in normalised objectives (see :attr:`OptimizationResult.hypervolume`)
REFERENCE = 1.1


@dataclass(frozen=True)
class Objective:
    """One objective: a metric, minimised, or maximised (``sense`` −1: its negative is minimised)."""

    metric: str
    sense: int = 1

    @property
    def name(self) -> str:
        return self.metric if self.sense == 1 else f"-{self.metric}"


@dataclass(frozen=True)
class Constraint:
    """``metric op limit`` with op ``"<="`` or ``">="``, satisfied within the metric's tolerance."""

    metric: str
    op: str
    limit: float

    def violation(self, value: float) -> float:
        """How far ``value`` is beyond the limit and its tolerance, in the metric's unit (≤ 0: satisfied)."""
        tol = pareto.tolerance(self.metric) + pareto.RTOL * abs(self.limit)
        return (value - self.limit if self.op == "<=" else self.limit - value) - tol


@dataclass
class OptimizationResult:
    """What :func:`optimize` found.

    Attributes
    ----------
    table : pandas.DataFrame
        Every design evaluated, one row each in the order first asked (the columns of
        :func:`~paminsa_pin.study.run`'s table, then ``generation``, the first generation that
        asked for it, 0 the initial sample, and ``feasible``: evaluated ``ok`` and every
        constraint satisfied).
    front : pandas.DataFrame
        The rows of ``table`` that are feasible and that no feasible design dominates (with the
        tolerances of :mod:`~paminsa_pin.study.pareto`), sorted by the first objective.
    hypervolume : numpy.ndarray
        Per generation, the hypervolume of the front of every design evaluated up to it,
        objectives normalised to (f − ideal)/(nadir − ideal) by the ideal and nadir points of the
        final front (``reference["ideal"]``, ``reference["nadir"]``, signed objectives: maximised
        ones negated), reference point 1.1 in every objective; 0 while no design is feasible.
    history : pandas.DataFrame
        Per generation: ``generation``, ``asked`` (designs the optimiser asked for), ``evaluated``
        (evaluated now; the others came from the store or an earlier generation), ``feasible``
        (feasible designs so far), ``front_size``, ``hypervolume``, ``evaluation_s`` (wall time
        of the generation's evaluation, s) and ``optimizer_s`` (the optimiser's own time, s).
    objectives, constraints : tuple
        As read (:class:`Objective`, :class:`Constraint`).
    status : str
        ``"ok"``, or ``"infeasible"`` when no evaluated design is feasible (``front`` is empty
        and ``message`` says which constraint came closest).
    message : str
        A one-line summary.
    """

    table: pd.DataFrame
    front: pd.DataFrame
    hypervolume: np.ndarray
    history: pd.DataFrame
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...]
    reference: dict = field(default_factory=dict)
    status: str = "ok"
    message: str = ""

    def objective_values(self, rows: pd.DataFrame | None = None) -> np.ndarray:
        """The signed objective values (maximised ones negated) of ``rows`` (default: the table), (N, m)."""
        rows = self.table if rows is None else rows
        return _signed(rows, self.objectives)


def parse_objectives(objectives, maximize: Sequence[str] | None = None) -> tuple[Objective, ...]:
    """Objective names (``"-name"``: maximised) and a ``maximize`` list → :class:`Objective` s.

    Raises ``ValueError`` for an unknown metric, ``evaluation_s`` (wall time), a repeated one.
    """
    if isinstance(objectives, str):
        objectives = [objectives]
    names = list(objectives)
    maximize = list(maximize or [])
    if not names:
        raise ValueError("optimize needs at least one objective (a metric name)")
    out: list[Objective] = []
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"an objective is a metric name, got {name!r}")
        metric = name[1:] if name.startswith("-") else name
        _check_metric(metric, "objective")
        out.append(Objective(metric, -1 if name.startswith("-") or metric in maximize else 1))
    for name in maximize:
        if name not in [o.metric for o in out]:
            raise ValueError(f"maximize names {name!r}, which is not one of the objectives {names}")
    metrics = [o.metric for o in out]
    if len(set(metrics)) != len(metrics):
        raise ValueError(f"an objective is given twice: {names}")
    return tuple(out)


def parse_constraints(constraints: Mapping | None) -> tuple[Constraint, ...]:
    """``{"metric": ("<=", value)}`` (or ``">="``) → :class:`Constraint` s; ``ValueError`` if malformed."""
    out = []
    for metric, spec in (constraints or {}).items():
        _check_metric(metric, "constraint")
        try:
            op, limit = spec
            limit = float(limit)
        except (TypeError, ValueError):
            raise ValueError(f"constraint {metric} must be (\"<=\" or \">=\", a number), got {spec!r}") from None
        if op not in ("<=", ">=") or not math.isfinite(limit):
            raise ValueError(f"constraint {metric} must be (\"<=\" or \">=\", a finite number), got {spec!r}")
        out.append(Constraint(metric, op, limit))
    return tuple(out)


def _check_metric(metric: str, what: str) -> None:
    if metric == "evaluation_s":
        raise ValueError(f"evaluation_s (wall time) cannot be an {what}: it differs from run to run")
    if metric not in METRICS:
        raise ValueError(f"unknown {what} metric {metric!r}; known: {[m for m in METRICS if m != 'evaluation_s']}")


def _signed(rows: pd.DataFrame, objectives: Sequence[Objective]) -> np.ndarray:
    if not len(objectives):
        return np.zeros((len(rows), 0))
    return np.column_stack([o.sense * rows[o.metric].to_numpy(dtype=float, na_value=np.nan) for o in objectives])


class _Encoding:
    """Genes ↔ designs: ranges as floats, choices as the cell ⌊u⌋ of a gene in [0, m]."""

    def __init__(self, space: DesignSpace):
        self.space = space
        self.ranges = list(space.ranges.items())
        self.choices = list(space.choices.items())
        self.lower = np.array([lo for _, (lo, _) in self.ranges] + [0.0] * len(self.choices))
        self.upper = np.array([hi for _, (_, hi) in self.ranges] + [float(len(v)) for _, v in self.choices])

    def repair(self, x: np.ndarray) -> np.ndarray:
        x = np.clip(np.asarray(x, dtype=float), self.lower, self.upper)
        j = len(self.ranges)
        cells = np.minimum(np.floor(x[:, j:]), self.upper[j:] - 1)
        x[:, j:] = cells + 0.5
        return x

    def design(self, genes: np.ndarray) -> dict:
        d: dict = {name: float(genes[j]) for j, (name, _) in enumerate(self.ranges)}
        for j, (name, values) in enumerate(self.choices, start=len(self.ranges)):
            d[name] = values[int(genes[j])]
        return d


def _algorithm(name: str, encoding: _Encoding, population: int, n_obj: int, atol: np.ndarray):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.algorithms.moo.nsga3 import NSGA3
    from pymoo.core.repair import Repair
    from pymoo.operators.sampling.lhs import LHS
    from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
    from pymoo.util.ref_dirs import get_reference_directions

    class ChoiceRepair(Repair):
        def _do(self, problem, X, **kwargs):
            return encoding.repair(X)

    class TolerantSorting:
        """pymoo's non-dominated sorting interface over :func:`pareto.fronts` (the tolerances)."""

        def do(self, F, return_rank=False, only_non_dominated_front=False, n_stop_if_ranked=None, **kwargs):
            found = pareto.fronts(F, atol, n_stop=1 if only_non_dominated_front else n_stop_if_ranked)
            if only_non_dominated_front:
                return found[0]
            if return_rank:
                rank = np.full(len(F), len(found), dtype=int)
                for r, front in enumerate(found):
                    rank[front] = r
                return found, rank
            return found

    common = {"sampling": LHS(), "repair": ChoiceRepair(), "eliminate_duplicates": True}
    if name == "nsga2":
        return NSGA2(pop_size=population, survival=RankAndCrowding(nds=TolerantSorting()), **common)
    partitions = 1
    while math.comb(partitions + 1 + n_obj - 1, n_obj - 1) <= population:
        partitions += 1
    ref_dirs = get_reference_directions("das-dennis", n_obj, n_partitions=partitions)
    return NSGA3(ref_dirs=ref_dirs, pop_size=population, **common)


def optimize(space: DesignSpace, objectives, *, constraints: Mapping | None = None,
             maximize: Sequence[str] | None = None, algorithm: str = "nsga2", population: int = 64,
             generations: int = 50, seed: int = 0, scheduler=None, workers: int | None = None,
             out: str | Path | None = None, progress: bool = True,
             poses: PoseSample = DEFAULT_POSES) -> OptimizationResult:
    """Search ``space`` for the designs that trade ``objectives`` off best under ``constraints``.

    Parameters
    ----------
    space : DesignSpace
        The design variables (ranges and choices, ``balance`` included) and their base.
    objectives : list of str
        Metric names of :data:`~paminsa_pin.study.metrics.METRICS`, each minimised; ``"-name"``
        (or ``name`` in ``maximize``) is maximised. Not ``evaluation_s``.
    constraints : dict, optional
        ``{"metric": ("<=", value)}`` or ``(">=", value)``, in the metric's unit; satisfied within
        the metric's tolerance (:mod:`~paminsa_pin.study.pareto`).
    maximize : list of str, optional
        Objectives to maximise.
    algorithm : {"nsga2", "nsga3"}
        pymoo's NSGA-II (crowding distance; its ranking uses the tolerant dominance) or NSGA-III
        (Das–Dennis reference directions, as many as fit in the population).
    population : int
        Designs per generation (≥ 4).
    generations : int
        Generations evaluated, the initial Latin-hypercube sample included (≥ 1).
    seed : int
        The optimiser's random seed (its own generator: nothing else is drawn from it).
    scheduler, workers, progress, poses
        As for :func:`~paminsa_pin.study.run` (``progress``: a bar of generations).
    out : str or Path, optional
        Parquet file of the table: rows are stored as they arrive (``<out>.parts/``) and a rerun
        with the same arguments replays the optimiser against them, evaluating only the designs
        not stored; consolidated at the end.

    Returns
    -------
    OptimizationResult
        Its ``front`` is the same bit for bit (but for ``evaluation_s``) for the same arguments
        whatever the scheduler and the number of workers, and after a resume.

    Raises
    ------
    ValueError
        For a bad argument (before anything is evaluated).
    """
    if not isinstance(space, DesignSpace):
        raise ValueError(f"space must be a DesignSpace, got {type(space).__name__}")
    objs = parse_objectives(objectives, maximize)
    cons = parse_constraints(constraints)
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
    for name, value in (("population", population), ("generations", generations), ("workers", workers)):
        _check_count(name, value)
    if population < 4:
        raise ValueError(f"population must be ≥ 4 designs, got {population}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an int ≥ 0, got {seed!r}")
    if not isinstance(poses, PoseSample):
        raise ValueError(f"poses must be a PoseSample, got {type(poses).__name__}")
    check_scheduler(scheduler)
    if workers is not None and scheduler is not None:
        raise ValueError(f"workers= sizes the embedded cluster (scheduler=None), got scheduler={scheduler!r}")

    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    encoding = _Encoding(space)
    atol = pareto.tolerances([o.metric for o in objs])
    problem = Problem(n_var=len(encoding.lower), n_obj=len(objs), n_ieq_constr=len(cons) + 1,
                      xl=encoding.lower, xu=encoding.upper)
    algo = _algorithm(algorithm, encoding, population, len(objs), atol)
    algo.setup(problem, termination=("n_gen", generations + 1), seed=seed, verbose=False)

    base = space.base
    variables = space.variables
    fill = {name: _design.base_value(name, base) for name in variables}
    store = ResultStore(out, poses.metadata()) if out is not None else None
    results = store.done() if store is not None else {}
    order: dict[str, tuple[int, dict]] = {}  # design_id → (first generation, design)
    history: list[dict] = []
    bar = tqdm(total=generations, unit="generation", desc="optimize", disable=not progress)

    def generation(client, g: int) -> None:
        t0 = time.perf_counter()
        pop = algo.ask()
        genes = pop.get("X")
        designs = [encoding.design(x) for x in genes]
        ids = [_design.design_id(d, base) for d in designs]
        todo = list({i: d for i, d in zip(ids, designs) if i not in results}.values())
        t1 = time.perf_counter()
        if todo:
            evaluate_missing(todo, base, poses, results, client, store=store, fill=fill, variables=variables,
                             checkpoint_s=0.0)
        t2 = time.perf_counter()
        for i, d in zip(ids, designs):
            order.setdefault(i, (g, d))
        rows = pd.DataFrame([_values(results[i], objs, cons) for i in ids])
        F, G = _pymoo_values(rows, objs, cons, atol)
        Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
        algo.tell(infills=pop)
        t3 = time.perf_counter()
        history.append({"generation": g, "asked": len(ids), "evaluated": len(todo),
                        "evaluation_s": t2 - t1, "optimizer_s": (t1 - t0) + (t3 - t2)})
        bar.update(1)

    try:
        if scheduler == "serial":
            for g in range(generations):
                generation(None, g)
        else:
            with client_for(scheduler, workers) as client:
                for g in range(generations):
                    generation(client, g)
    finally:
        bar.close()

    ids = list(order)
    table = to_frame([{**fill, **results[i], **order[i][1]} for i in ids], variables)
    table["generation"] = np.array([order[i][0] for i in ids], dtype=np.int64)
    table["feasible"] = feasible(table, cons)
    table.attrs.update(pose_sample=poses.metadata(), evaluated=sum(h["evaluated"] for h in history),
                       objectives=[o.name for o in objs], constraints={c.metric: [c.op, c.limit] for c in cons})
    if store is not None:
        store.consolidate(table)
    return _result(table, objs, cons, pd.DataFrame(history))


def feasible(table: pd.DataFrame, constraints: Sequence[Constraint]) -> np.ndarray:
    """True for the rows evaluated ``ok`` that satisfy every constraint (within its tolerance)."""
    ok = (table["status"] == "ok").to_numpy().copy()
    for c in constraints:
        values = table[c.metric].to_numpy(dtype=float, na_value=np.nan)
        with np.errstate(invalid="ignore"):
            ok &= np.array([c.violation(v) <= 0 if np.isfinite(v) else False for v in values], dtype=bool)
    return ok


def _values(row: dict, objs, cons) -> dict:
    out = {"ok": row["status"] == "ok"}
    for metric in {o.metric for o in objs} | {c.metric for c in cons}:
        value = row.get(metric)
        out[metric] = np.nan if value is None or pd.isna(value) else float(value)
    return out


def _pymoo_values(rows: pd.DataFrame, objs, cons, atol) -> tuple[np.ndarray, np.ndarray]:
    """F (signed objectives, |f| ≤ atol snapped to 0) and G (violations; failed designs
    :data:`FAILED_VIOLATION`) of the rows, in order."""
    ok = rows["ok"].to_numpy(dtype=bool)
    F = _signed(rows, objs)
    F = np.where(np.abs(F) <= atol, 0.0, F)
    G = np.zeros((len(rows), len(cons) + 1))
    for j, c in enumerate(cons):
        G[:, j] = [c.violation(v) for v in rows[c.metric].to_numpy(dtype=float)]
    G[~ok, :] = FAILED_VIOLATION
    F[~ok, :] = FAILED_VIOLATION
    return F, G


def _result(table: pd.DataFrame, objs, cons, history: pd.DataFrame) -> OptimizationResult:
    values = _signed(table, objs)
    feas = table["feasible"].to_numpy(dtype=bool)
    atol = pareto.tolerances([o.metric for o in objs])
    front_mask = np.zeros(len(table), dtype=bool)
    front_mask[np.flatnonzero(feas)[pareto.nondominated(values[feas], atol)]] = True
    front = table[front_mask]
    front = front.iloc[np.lexsort(values[front_mask].T[::-1])] if len(front) else front
    gens = table["generation"].to_numpy()
    n_gen = len(history)
    hv = np.zeros(n_gen)
    reference: dict = {}
    front_sizes, n_feasible = [], []
    if front_mask.any():
        ideal, nadir = values[front_mask].min(axis=0), values[front_mask].max(axis=0)
        reference = {"ideal": ideal.tolist(), "nadir": nadir.tolist(), "point": REFERENCE}
    for g in range(n_gen):
        upto = feas & (gens <= g)
        n_feasible.append(int(upto.sum()))
        if not upto.any():
            front_sizes.append(0)
            continue
        nd = pareto.nondominated(values[upto], atol)
        front_sizes.append(int(nd.sum()))
        hv[g] = pareto.hypervolume(values[upto][nd], np.array(reference["ideal"]), np.array(reference["nadir"]))
    if len(history):
        history = history.assign(feasible=n_feasible, front_size=front_sizes, hypervolume=hv)
    status, message = "ok", f"{len(front)} designs on the front, {int(feas.sum())} feasible of {len(table)} evaluated"
    if not feas.any():
        status, message = "infeasible", _infeasible_message(table, cons)
    return OptimizationResult(table, front, hv, history, tuple(objs), tuple(cons), reference, status, message)


def _infeasible_message(table: pd.DataFrame, cons) -> str:
    ok = table[table["status"] == "ok"]
    if not len(ok):
        return f"no feasible design: none of the {len(table)} designs asked for could be evaluated (invalid or failed)"
    worst = []
    for c in cons:
        v = ok[c.metric].to_numpy(dtype=float)
        best = float(v.min() if c.op == "<=" else v.max())
        worst.append(f"{c.metric} {c.op} {c.limit:g} (closest: {best:.6g} {METRICS[c.metric][0]})")
    return (f"no feasible design among the {len(table)} evaluated ({len(ok)} ok): the constraints "
            + "; ".join(worst) + " are not met together")
