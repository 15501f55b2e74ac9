"""Design spaces: ranges and choices of design variables, sampled (Sobol, LHS, random) or gridded."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from scipy.stats import qmc

from ..exceptions import ParameterError
from ..parameters import PaminsaParameters
from .design import BALANCE, check_design, check_variable

METHODS = ("sobol", "lhs", "random")


class Designs(list):
    """A list of designs (dicts) that remembers the base parameter set they modify.

    Attributes
    ----------
    base : PaminsaParameters
        The parameter set every design overrides.
    """

    def __init__(self, designs=(), base: PaminsaParameters | None = None):
        super().__init__(designs)
        self.base = base if base is not None else PaminsaParameters.paper()

    def __getitem__(self, index):
        """A design, or for a slice the Designs it holds (with the same base)."""
        item = super().__getitem__(index)
        return Designs(item, self.base) if isinstance(index, slice) else item

    def __repr__(self) -> str:
        return f"Designs({len(self)} designs, variables {sorted({k for d in self for k in d})})"


class DesignSpace:
    """Ranges and choices of design variables around a base parameter set.

    Parameters
    ----------
    ranges : dict of str to (float, float), optional
        Continuous variables: a float field of PaminsaParameters → (low, high), SI units, low < high.
    choices : dict of str to list, optional
        Discrete variables: a float field → its values, or ``"balance"`` → balancing options
        (``"none"``, ``"joint7"``, ``"B3:<d>"``, ``"B8:<d>"``, d in m).
    base : PaminsaParameters, optional
        The parameter set the designs modify (default: the paper's).

    Raises
    ------
    ParameterError
        For a variable that is not a float field (or a derived length ``l_B7``, ``l_B8``), a
        variable given twice, an empty choice, a bad range or balancing option.
    """

    def __init__(self, ranges: dict[str, tuple[float, float]] | None = None,
                 choices: dict[str, list] | None = None, base: PaminsaParameters | None = None):
        self.base = base if base is not None else PaminsaParameters.paper()
        if not isinstance(self.base, PaminsaParameters):
            raise ParameterError(f"base must be a PaminsaParameters, got {type(base).__name__}")
        self.ranges: dict[str, tuple[float, float]] = {}
        for name, bounds in (ranges or {}).items():
            check_variable(name)
            if name == BALANCE:
                raise ParameterError("'balance' is a choice of options, not a range")
            lo, hi = _bounds(name, bounds)
            self.ranges[name] = (lo, hi)
        self.choices: dict[str, list] = {}
        for name, values in (choices or {}).items():
            if name in self.ranges:
                raise ParameterError(f"{name} is given both as a range and as a choice")
            values = list(values) if isinstance(values, (list, tuple)) else [values]
            if not values:
                raise ParameterError(f"choice {name} has no values")
            for value in values:
                check_design({name: value})
            self.choices[name] = [v if name == BALANCE else float(v) for v in values]
        if not self.variables:
            raise ParameterError("a design space needs at least one range or choice")

    @property
    def variables(self) -> tuple[str, ...]:
        """The design variables: the ranges', then the choices' names."""
        return (*self.ranges, *self.choices)

    def __repr__(self) -> str:
        return f"DesignSpace(ranges={self.ranges}, choices={self.choices})"

    def sample(self, n: int, method: str = "sobol", seed: int = 0) -> Designs:
        """n designs drawn from the space, reproducible by seed.

        Every variable is one dimension of a point of [0, 1)^d: a range maps it linearly to
        [low, high), a choice of m values takes value ⌊m u⌋. ``"sobol"`` (scrambled; n a power of 2
        keeps its balance properties, scipy warns otherwise), ``"lhs"`` (Latin hypercube) or
        ``"random"`` (uniform), from ``scipy.stats.qmc`` seeded with ``seed``.
        """
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(f"n must be an int ≥ 1, got {n!r}")
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS} (or use grid()), got {method!r}")
        d = len(self.variables)
        if method == "sobol":
            u = qmc.Sobol(d, scramble=True, rng=seed).random(n)
        elif method == "lhs":
            u = qmc.LatinHypercube(d, rng=seed).random(n)
        else:
            u = np.random.default_rng(seed).random((n, d))
        columns: dict[str, list] = {}
        for j, (name, (lo, hi)) in enumerate(self.ranges.items()):
            columns[name] = [float(x) for x in lo + (hi - lo) * u[:, j]]
        for j, (name, values) in enumerate(self.choices.items(), start=len(self.ranges)):
            index = np.minimum((u[:, j] * len(values)).astype(int), len(values) - 1)
            columns[name] = [values[i] for i in index]
        return Designs(({name: columns[name][i] for name in self.variables} for i in range(n)), self.base)

    def grid(self, points: int | dict[str, int]) -> Designs:
        """The full factorial: ``points`` evenly spaced values per range (ends included) × every choice.

        ``points`` is one count for every range or a dict range name → count (each ≥ 2). The last
        variable varies fastest.
        """
        counts = {name: points for name in self.ranges} if isinstance(points, int) else dict(points)
        if set(counts) != set(self.ranges):
            raise ValueError(f"grid needs a count for each range {list(self.ranges)}, got {list(counts)}")
        axes: list[list[Any]] = []
        for name, (lo, hi) in self.ranges.items():
            count = counts[name]
            if isinstance(count, bool) or not isinstance(count, int) or count < 2:
                raise ValueError(f"grid count of {name} must be an int ≥ 2, got {count!r}")
            axes.append([float(x) for x in np.linspace(lo, hi, count)])
        axes += list(self.choices.values())
        return Designs((dict(zip(self.variables, values)) for values in itertools.product(*axes)), self.base)


def _bounds(name: str, bounds) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"range of {name} must be (low, high), got {bounds!r}") from exc
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"range of {name} must be finite with low < high, got ({lo}, {hi})")
    return lo, hi
