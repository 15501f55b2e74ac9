"""The designer's question as an optimisation: Adept cycle time against moving mass, balanced.

Runs ``balanced_front.toml`` (k, l_B4 and five counterweight options; statically balanced and
M1–M3 under 4 N·m along the paper-like motion; NSGA-II, 24 designs × 10 generations, a few minutes on two cores),
writes the interactive page of the front (``--out``, default ``balanced_front/``: ``front.html``,
``designs/<id>.toml``, ``table.parquet``, resumed from on a rerun) and draws the front into
``examples/figures/optimize_balanced_front.png``.

    python examples/studies/balanced_front.py [--scheduler serial|tcp://HOST:PORT] [--workers N]
                                              [--out DIR] [--figures DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from matplotlib.figure import Figure

from paminsa_pin import study
from paminsa_pin.study.config import load_study
from paminsa_pin.study.page import write_page
from paminsa_pin.study.summary import label

HERE = Path(__file__).resolve().parent


def figure(result) -> Figure:
    """Every evaluated design (infeasible ones as crosses), the front in red, one colour per option."""
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    ax, hv = fig.subplots(1, 2, width_ratios=(2.2, 1))
    table = result.table[result.table["status"] == "ok"]
    x, y = "moving_mass", "cycle_time"
    for option, rows in table.groupby("balance", sort=False):
        ok = rows[rows["feasible"]]
        bad = rows[~rows["feasible"]]
        points = ax.scatter(ok[x].astype(float), ok[y].astype(float), s=18, label=f"{option}")
        ax.scatter(bad[x].astype(float), bad[y].astype(float), s=14, marker="x", alpha=0.35,
                   color=points.get_facecolor()[0])
    front = result.front.sort_values(x)
    ax.plot(front[x].astype(float), front[y].astype(float), "o-", color="tab:red", mfc="none", ms=10,
            label=f"Pareto front ({len(front)})")
    ax.set_xlabel(label(x))
    ax.set_ylabel(label(y))
    ax.grid(alpha=0.3)
    ax.legend(title="counterweight (× infeasible)", fontsize=8)
    ax.set_title("Statically balanced designs: Adept cycle time against moving mass")
    hv.plot(range(len(result.hypervolume)), result.hypervolume, "o-")
    hv.set_xlabel("generation")
    hv.set_ylabel("hypervolume of the front [1]")
    hv.grid(alpha=0.3)
    hv.set_title("Convergence (normalised objectives)")
    return fig


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scheduler", default=None, help="'serial' or a Dask scheduler address (default: local cluster)")
    ap.add_argument("--workers", type=int, default=None, help="worker processes of the local cluster")
    ap.add_argument("--out", default="balanced_front", help="folder of the table, the page and the front's designs")
    ap.add_argument("--figures", default=str(HERE.parent / "figures"), help="folder of the PNG figure")
    args = ap.parse_args(argv)
    spec = load_study(HERE / "balanced_front.toml")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = study.optimize(spec.space, scheduler=args.scheduler, workers=args.workers, out=out / "table.parquet",
                            **spec.optimize_arguments())
    mask = result.table["design_id"].isin(result.front["design_id"]).to_numpy()
    write_page(out / "front.html", result.table, [o.name for o in result.objectives], mask, base=spec.space.base,
               feasible=result.table["feasible"].to_numpy(), hypervolume=result.hypervolume,
               title="Balanced PAMINSA: Adept cycle time against moving mass", notes=[result.message])
    path = Path(args.figures) / "optimize_balanced_front.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    figure(result).savefig(path, dpi=110)
    print(result.message)
    for _, row in result.front.iterrows():
        print(f"  k = {row['k']:.3f}, l_B4 = {row['l_B4']:.4f} m, {row['balance']:>8}: "
              f"cycle {row['cycle_time']:.4f} s, peak {row['peak_dynamic_torque']:.3f} N·m, "
              f"mass {row['moving_mass']:.2f} kg ({row['design_id']})")
    print(f"written {path}, {out / 'front.html'}, {out / 'designs'}/")


if __name__ == "__main__":
    main()
