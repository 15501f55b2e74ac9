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
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..exceptions import ParameterError
from ..parameters import PaminsaParameters, read_toml
from .metrics import PoseSample
from .space import Designs, DesignSpace

_SECTIONS = {"base", "ranges", "choices", "sampling", "poses"}


@dataclass(frozen=True)
class Study:
    """A study read from TOML: its space, its designs and its pose sample."""

    space: DesignSpace
    designs: Designs
    poses: PoseSample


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
    if n is None:
        raise ParameterError(f"{path}: [sampling] needs n (points per range for a grid, designs otherwise)")
    pose_keys = dict(data.get("poses", {}))
    n_poses, pose_seed = pose_keys.pop("n", PoseSample.n), pose_keys.pop("seed", PoseSample.seed)
    if pose_keys:
        raise ParameterError(f"{path}: unknown key(s) {sorted(pose_keys)} in [poses]; known: n, seed")
    try:
        poses = PoseSample(n_poses, pose_seed)
        designs = space.grid(n) if method == "grid" else space.sample(n, method=method, seed=seed)
    except ValueError as exc:
        raise ParameterError(f"{path}: {exc}") from exc
    return Study(space, designs, poses)
