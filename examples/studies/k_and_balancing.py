"""The paper's question as a design study: k and the counterweight option against the torques.

Runs ``k_and_balancing.toml`` (11 values of the amplification factor k × no counterweight, a
joint-7 counterweight, a counterweight on B3 extended by 5 cm: 33 designs, about 10 s on two
cores) and draws, against k, the static and dynamic torques of M1–M3, M4's forces and the moving
mass, one line per option.

    python examples/studies/k_and_balancing.py [--scheduler serial|tcp://HOST:PORT] [--workers N]
                                               [--table FILE.parquet] [--out DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from matplotlib.figure import Figure

from paminsa_pin import study
from paminsa_pin.study.config import load_study
from paminsa_pin.study.summary import label

HERE = Path(__file__).resolve().parent
PANELS = (
    ("max_static_torque", "static torque M1–M3, max over the regular region"),
    ("peak_dynamic_torque", "dynamic torque M1–M3, paper-like trajectory (RMS dashed)"),
    ("peak_dynamic_force", "M4: peak dynamic force (static force at H0 dashed)"),
    ("moving_mass", "moving mass, counterweights included"),
)
DASHED = {"peak_dynamic_torque": "rms_dynamic_torque", "peak_dynamic_force": "static_force_H0"}


def figure(table) -> Figure:
    """Four panels against k, one line per balancing option."""
    fig = Figure(figsize=(12, 8), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    ok = table[table["status"] == "ok"]
    for ax, (column, title) in zip(axes, PANELS):
        for option, rows in ok.groupby("balance", sort=False):
            rows = rows.sort_values("k")
            line, = ax.plot(rows["k"], rows[column].to_numpy(float), "o-", label=option)
            if column in DASHED:
                ax.plot(rows["k"], rows[DASHED[column]].to_numpy(float), "--", color=line.get_color())
        ax.set_title(title)
        ax.set_xlabel(label("k"))
        ax.set_ylabel(label(column))
        ax.grid(alpha=0.3)
    axes[0].legend(title="counterweight")
    fig.suptitle("Amplification factor k and counterweights: what balancing costs dynamically")
    return fig


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scheduler", default=None, help="'serial' or a Dask scheduler address (default: local cluster)")
    ap.add_argument("--workers", type=int, default=None, help="worker processes of the local cluster")
    ap.add_argument("--table", default="k_and_balancing.parquet", help="the study's Parquet table (resumed)")
    ap.add_argument("--out", default=str(HERE.parent / "figures"), help="folder of the figure")
    args = ap.parse_args(argv)
    spec = load_study(HERE / "k_and_balancing.toml")
    table = study.run(spec.designs, scheduler=args.scheduler, workers=args.workers, out=args.table, poses=spec.poses)
    path = Path(args.out) / "study_k_and_balancing.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    figure(table).savefig(path, dpi=110)
    ok = table[table["status"] == "ok"]
    for option, rows in ok.groupby("balance", sort=False):
        best = rows.loc[rows["peak_dynamic_torque"].astype(float).idxmin()]
        print(f"{option:>8}: lowest peak dynamic torque {best['peak_dynamic_torque']:.3f} N·m at k = {best['k']:.2f} "
              f"(max static torque {best['max_static_torque']:.3g} N·m, M4 peak {best['peak_dynamic_force']:.1f} N)")
    print(f"written {path} and {args.table}")


if __name__ == "__main__":
    main()
