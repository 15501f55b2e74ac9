"""``paminsa study STUDY.toml --out results.parquet [--scheduler serial|ADDRESS] [--workers N]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli_types import input_file, integer_at_least, output_file

#: argument type: an integer ≥ 1 (worker processes)
workers_count = integer_at_least(1, "worker processes")


def scheduler_name(text: str) -> str:
    """Argument type: ``serial`` or a scheduler address ``tcp://host:port``."""
    if text != "serial" and "://" not in text:
        raise argparse.ArgumentTypeError(f"must be 'serial' or an address tcp://host:port, got {text!r}")
    return text


def where_it_runs(p) -> None:
    """The options a study and an optimisation share: ``--scheduler``, ``--workers``, ``--no-progress``."""
    p.add_argument("--scheduler", type=scheduler_name, default=None, help="'serial' (no Dask) or a Dask "
                   "scheduler address tcp://host:port (default: an embedded local cluster, a worker per core)")
    p.add_argument("--workers", type=workers_count, default=None, help="worker processes of the embedded cluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_parser(subparsers) -> None:
    """``add_study(subparsers)`` of ``paminsa``'s SUBCOMMANDS: the ``study`` subcommand."""
    p = subparsers.add_parser("study", help="a design study (STUDY.toml) on Dask: Parquet table + summary")
    p.add_argument("study", metavar="STUDY.toml", type=input_file,
                   help="the study: base, [ranges], [choices], [sampling], [poses]")
    p.add_argument("--out", metavar="FILE", type=output_file, default=Path("results.parquet"),
                   help="Parquet table, resumed if present (default: results.parquet); the summary goes "
                   "beside it (.md, .png)")
    where_it_runs(p)
    p.set_defaults(func=cmd_study)


def cmd_study(args) -> None:
    """Run the study of ``args.study`` and write its table and summary."""
    from ..exceptions import ParameterError
    from .config import load_study
    from .runner import run
    from .summary import write_summary

    study = load_study(args.study)
    if study.designs is None:
        raise ParameterError(f"{args.study}: no [sampling] table, so no designs to run: add one "
                             "(method, n, seed), or search the space with paminsa optimize")
    table = run(study.designs, scheduler=args.scheduler, workers=args.workers, out=args.out,
                poses=study.poses, progress=not args.no_progress)
    files = write_summary(table, Path(args.out).with_suffix(".md"), title=f"Design study {Path(args.study).name}",
                          base=study.designs.base)
    counts = table["status"].value_counts()
    print(f"{len(table)} designs ({table.attrs['evaluated']} evaluated now): "
          + ", ".join(f"{counts.get(s, 0)} {s}" for s in ("ok", "invalid", "failed")))
    print("written:\n  " + "\n  ".join(str(f) for f in [Path(args.out), *files]))
