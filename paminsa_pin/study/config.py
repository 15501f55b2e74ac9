"""STUDY.toml: a design study written down (base parameters, ranges, choices, sampling, poses).

::

    base = "paper"              # or a parameter file (PaminsaParameters.to_toml), relative to this file
    [ranges]                    # continuous variables: [low, high], SI units
    k = [2.5, 4.0]
    [choices]                   # discrete variables: lists of values / balancing options
    balance = ["none", "joint7", "B3:0.05"]
    [sampling]
    method = "grid"             # grid | sobol | lhs | random
    n = 7                       # grid: points per range (or a table {k = 7}); otherwise designs
    seed = 0                    # sobol / lhs / random
    [poses]                     # optional: the pose sample of the regular test region
    n = 1000
    seed = 0

An optimisation (``paminsa optimize``) reads the same file (``[sampling]`` is then not needed)
and three more tables::

    [objectives]
    minimize = ["peak_dynamic_torque", "moving_mass"]   # metric names
    maximize = ["singularity_free_radius"]              # optional
    [constraints]                                       # metric = ["<=" or ">=", value], SI units
    max_static_torque = ["<=", 1e-6]
    [optimizer]                                         # optional, these are the defaults
    algorithm = "nsga2"                                 # or "nsga3"
    population = 64
    generations = 50
    seed = 0
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import ParameterError
from ..parameters import PaminsaParameters, read_toml
from .metrics import PoseSample
from .space import Designs, DesignSpace

_SECTIONS = {"base", "ranges", "choices", "sampling", "poses", "objectives", "constraints", "optimizer"}
_OPTIMIZER = {"algorithm": "nsga2", "population": 64, "generations": 50, "seed": 0}


@dataclass(frozen=True)
class Study:
    """A study read from TOML: its space, its designs (None without ``[sampling]``), its pose
    sample, and what an optimisation of it seeks (empty without ``[objectives]``)."""

    space: DesignSpace
    designs: Designs | None
    poses: PoseSample
    objectives: tuple[str, ...] = ()
    maximize: tuple[str, ...] = ()
    constraints: dict = field(default_factory=dict)
    optimizer: dict = field(default_factory=lambda: dict(_OPTIMIZER))

    def optimize_arguments(self) -> dict:
        """The keyword arguments of :func:`~paminsa_pin.study.optimizer.optimize` but the scheduler's."""
        return {"objectives": list(self.objectives), "maximize": list(self.maximize),
                "constraints": dict(self.constraints), "poses": self.poses, **self.optimizer}


def load_study(path: str | Path) -> Study:
    """Read a STUDY.toml (see the module doc); raises :class:`ParameterError` naming the file."""
    path = Path(path)
    data = read_toml(path, "study file")
    unknown = set(data) - _SECTIONS
    if unknown:
        raise ParameterError(f"{path}: unknown key(s) {sorted(unknown)}; known: {sorted(_SECTIONS)}")
    base_name = data.get("base", "paper")
    if not isinstance(base_name, str):
        raise ParameterError(f"{path}: base must be \"paper\" or a parameter file name, got {base_name!r}")
    base = PaminsaParameters.paper() if base_name == "paper" else PaminsaParameters.from_toml(path.parent / base_name)
    try:
        space = DesignSpace(data.get("ranges"), data.get("choices"), base=base)
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from exc
    sampling = dict(data.get("sampling", {}))
    method = sampling.pop("method", "sobol")
    n = sampling.pop("n", None)
    seed = sampling.pop("seed", 0)
    if sampling:
        raise ParameterError(f"{path}: unknown key(s) {sorted(sampling)} in [sampling]; known: method, n, seed")
    if n is None and "sampling" in data:
        raise ParameterError(f"{path}: [sampling] needs n (points per range for a grid, designs otherwise)")
    pose_keys = dict(data.get("poses", {}))
    n_poses, pose_seed = pose_keys.pop("n", PoseSample.n), pose_keys.pop("seed", PoseSample.seed)
    if pose_keys:
        raise ParameterError(f"{path}: unknown key(s) {sorted(pose_keys)} in [poses]; known: n, seed")
    try:
        poses = PoseSample(n_poses, pose_seed)
        designs = (None if n is None else space.grid(n) if method == "grid"
                   else space.sample(n, method=method, seed=seed))
    except ValueError as exc:
        raise ParameterError(f"{path}: {exc}") from exc
    return Study(space, designs, poses, *_optimization(path, data))


def _optimization(path: Path, data: dict) -> tuple:
    """The [objectives], [constraints] and [optimizer] tables, checked as optimize() checks them."""
    from .optimizer import parse_constraints, parse_objectives

    objectives = dict(data.get("objectives", {}))
    minimize, maximize = objectives.pop("minimize", []), objectives.pop("maximize", [])
    if objectives:
        raise ParameterError(f"{path}: unknown key(s) {sorted(objectives)} in [objectives]; known: minimize, maximize")
    if not all(isinstance(v, list) and all(isinstance(x, str) for x in v) for v in (minimize, maximize)):
        raise ParameterError(f"{path}: [objectives] minimize and maximize are lists of metric names")
    names = tuple(minimize) + tuple(maximize)
    constraints = {k: tuple(v) if isinstance(v, list) else v for k, v in data.get("constraints", {}).items()}
    optimizer = dict(_OPTIMIZER)
    given = dict(data.get("optimizer", {}))
    unknown = set(given) - set(_OPTIMIZER)
    if unknown:
        raise ParameterError(f"{path}: unknown key(s) {sorted(unknown)} in [optimizer]; known: {sorted(_OPTIMIZER)}")
    optimizer.update(given)
    try:
        if names:
            parse_objectives(names, maximize)
        parse_constraints(constraints)
    except ValueError as exc:
        raise ParameterError(f"{path}: {exc}") from exc
    if "constraints" in data and not names:
        raise ParameterError(f"{path}: [constraints] need [objectives] (minimize = [...], maximize = [...])")
    return names, tuple(maximize), constraints, optimizer
