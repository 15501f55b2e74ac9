"""Design studies: sweeps of the PAMINSA's design, evaluated in parallel on Dask.

    from paminsa_pin import study
    space = study.DesignSpace(ranges={"k": (2.5, 4.0)}, choices={"balance": ["none", "joint7"]})
    table = study.run(space.sample(64, method="sobol", seed=0), scheduler=None, out="results.parquet")
    row = study.evaluate({"k": 3.2, "balance": "joint7"})

One concern per module: ``design`` (what a design is, its id), ``space`` (sampling, grids),
``metrics`` (:func:`evaluate`), ``boundary`` (the singularity-free radius), ``runner``
(:func:`run`: schedulers, chunks, resume), ``store`` (the Parquet table), ``optimizer``
(:func:`optimize`: NSGA-II/III on the runner), ``pareto`` (dominance with tolerances,
hypervolume), ``summary`` (Markdown and figures), ``page`` (the interactive HTML page),
``config`` (STUDY.toml), ``cli`` (``paminsa study``, ``paminsa optimize``).

The names below are imported on first use (``paminsa``'s other subcommands do not pay for
pandas, scipy.stats and Dask).
"""

import importlib

_EXPORTS = {"METRICS": "metrics", "PoseSample": "metrics", "evaluate": "metrics", "run": "runner",
            "Designs": "space", "DesignSpace": "space", "optimize": "optimizer",
            "OptimizationResult": "optimizer"}
__all__ = ["METRICS", "DesignSpace", "Designs", "OptimizationResult", "PoseSample", "evaluate", "optimize", "run"]


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
