"""``paminsa optimize STUDY.toml --out DIR [--scheduler serial|ADDRESS] [--workers N]``.

Writes ``DIR/table.parquet`` (every design evaluated; resumed from on a rerun), ``DIR/front.html``
(the page of :mod:`~paminsa_pin.study.page`), ``DIR/designs/<design_id>.toml`` (the front's
parameter sets, for ``paminsa report --params``) and ``DIR/history.csv`` (per generation).
Heavy imports (pandas, pymoo, Dask, plotly) happen in :func:`cmd_optimize` only.
"""

from __future__ import annotations

from pathlib import Path

from ..cli_types import input_file, output_folder
from .cli import where_it_runs


def add_optimize(subparsers) -> None:
    """``add_optimize(subparsers)`` of ``paminsa``'s SUBCOMMANDS: the ``optimize`` subcommand."""
    p = subparsers.add_parser("optimize", help="a design optimisation (STUDY.toml with [objectives]) on Dask: "
                              "table, front page, front designs")
    p.add_argument("study", metavar="STUDY.toml", type=input_file,
                   help="the study: base, [ranges], [choices], [objectives], [constraints], [optimizer], [poses]")
    p.add_argument("--out", metavar="DIR", type=output_folder, default=Path("optimization"),
                   help="output folder (created; resumed from if it holds a table): table.parquet, front.html, "
                   "designs/<id>.toml, history.csv (default: optimization)")
    where_it_runs(p)
    p.set_defaults(func=cmd_optimize)


def cmd_optimize(args) -> None:
    """Run the optimisation of ``args.study`` and write its table, page and front designs."""
    from ..exceptions import ParameterError
    from .config import load_study
    from .optimizer import optimize
    from .page import write_page

    study = load_study(args.study)
    if not study.objectives:
        raise ParameterError(f"{args.study}: no [objectives] table (minimize = [...], maximize = [...]) "
                             "to optimise")
    out = Path(args.out)
    out.mkdir(exist_ok=True)
    result = optimize(study.space, scheduler=args.scheduler, workers=args.workers, out=out / "table.parquet",
                      progress=not args.no_progress, **study.optimize_arguments())
    result.history.to_csv(out / "history.csv", index=False)
    files = write_page(out / "front.html", result.table, [o.name for o in result.objectives],
                       result.table["design_id"].isin(result.front["design_id"]).to_numpy(),
                       base=study.space.base, feasible=result.table["feasible"].to_numpy(),
                       hypervolume=result.hypervolume, title=f"Design optimisation {Path(args.study).name}",
                       notes=[result.message])
    print(f"{len(result.table)} designs ({result.table.attrs['evaluated']} evaluated now): {result.message}")
    print("written:\n  " + "\n  ".join(str(f) for f in [out / "table.parquet", out / "history.csv", *files[:1]])
          + f"\n  {out / 'designs'}/ ({len(files) - 1} parameter files)")
    if result.status != "ok":
        raise ParameterError(result.message)
