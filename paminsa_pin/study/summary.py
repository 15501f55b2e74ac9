"""A study's summary: the Pareto front, a scatter matrix, the best designs, as Markdown + PNG figures.

Figures are ``matplotlib.figure.Figure`` objects (no pyplot, no backend switching).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ..parameters import PaminsaParameters
from .columns import label, variables
from .design import BALANCE

#: the Pareto objectives, all minimised
OBJECTIVES = ("max_static_torque", "peak_dynamic_torque", "moving_mass")
#: the metrics of the scatter matrix (with the numeric design variables before them)
SCATTER = ("max_static_torque", "peak_dynamic_torque", "rms_dynamic_torque", "peak_dynamic_force",
           "moving_mass", "workspace_coverage", "singularity_free_radius")

def pareto_front(table: pd.DataFrame, objectives=OBJECTIVES, atol: dict[str, float] | None = None) -> pd.Series:
    """True for the ok designs that no other ok design dominates (all ``objectives`` minimised).

    Values within the tolerance of :mod:`~paminsa_pin.study.pareto` (per metric, ``atol``
    overriding; plus 1e-9 relative) are equal: balanced designs whose static torques are round-off
    (1e-14 N·m) are not ranked by it.
    """
    from .pareto import nondominated, tolerances

    ok = table.index[table["status"] == "ok"]
    values = table.loc[ok, list(objectives)].to_numpy(dtype=float)
    out = pd.Series(False, index=table.index)
    out[ok[nondominated(values, tolerances(objectives, atol))]] = True
    return out


def best_designs(table: pd.DataFrame, n: int = 10) -> pd.DataFrame:
    """The Pareto designs with the lowest peak dynamic torque (at most n), variables and objectives."""
    front = table[pareto_front(table)].sort_values(["peak_dynamic_torque", "max_static_torque"])
    return front[["design_id", *variables(table), *OBJECTIVES, "peak_dynamic_force"]].head(n)


def _groups(table: pd.DataFrame):
    if BALANCE in table.columns:
        return [(str(option), table[BALANCE] == option) for option in dict.fromkeys(table[BALANCE])]
    return [("designs", pd.Series(True, index=table.index))]


def scatter_matrix_figure(table: pd.DataFrame, columns=None) -> Figure:
    """Pairwise scatter plots of the ok designs (lower triangle; histograms on the diagonal), coloured by
    balancing option."""
    ok = table[table["status"] == "ok"]
    columns = list(columns or [c for c in variables(table) if c != BALANCE] + list(SCATTER))
    n = len(columns)
    fig = Figure(figsize=(2.1 * n, 2.1 * n), layout="constrained")
    axes = fig.subplots(n, n, squeeze=False)
    groups = _groups(ok)
    for i, ci in enumerate(columns):
        for j, cj in enumerate(columns):
            ax = axes[i, j]
            if j > i:  # a corner plot: the lower triangle holds every pair once
                ax.set_visible(False)
                continue
            if i == j:
                edges = np.histogram_bin_edges(ok[ci].to_numpy(float), bins=15)
                ax.hist([ok.loc[rows, ci].to_numpy(float) for _, rows in groups], bins=edges, stacked=True,
                        label=[name for name, _ in groups])
            else:
                for name, rows in groups:
                    ax.scatter(ok.loc[rows, cj].to_numpy(float), ok.loc[rows, ci].to_numpy(float), s=8,
                               alpha=0.7, label=name)
            if i == n - 1:
                ax.set_xlabel(label(cj), fontsize=7)
            if j == 0:
                ax.set_ylabel(label(ci), fontsize=7)
            ax.tick_params(labelsize=6)
    if len(groups) > 1:
        fig.legend(*axes[1, 0].get_legend_handles_labels(), loc="upper right", title=BALANCE)
    fig.suptitle(f"{len(ok)} evaluated designs")
    return fig


def pareto_figure(table: pd.DataFrame) -> Figure:
    """Max static torque against peak dynamic torque, coloured by moving mass; the Pareto front ringed."""
    ok = table["status"] == "ok"
    front = pareto_front(table)
    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    ax = fig.subplots()
    x, y = (table.loc[ok, c].to_numpy(float) for c in OBJECTIVES[:2])
    points = ax.scatter(x, y, c=table.loc[ok, "moving_mass"].to_numpy(float), cmap="viridis", s=22)
    ax.scatter(table.loc[front, OBJECTIVES[0]].to_numpy(float), table.loc[front, OBJECTIVES[1]].to_numpy(float),
               s=90, facecolors="none", edgecolors="tab:red", label="Pareto front (the three objectives)")
    fig.colorbar(points, ax=ax, label=label("moving_mass"))
    ax.set_xlabel(label(OBJECTIVES[0]))
    ax.set_ylabel(label(OBJECTIVES[1]))
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Static against dynamic torque (M1–M3), moving mass in colour")
    return fig


def _markdown_table(frame: pd.DataFrame) -> list[str]:
    head = [label(c) for c in frame.columns]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, row in frame.iterrows():
        cells = [f"{v:.4g}" if isinstance(v, float) else str(v).replace("|", "\\|") for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def write_summary(table: pd.DataFrame, path: str | Path, title: str = "Design study",
                  base: PaminsaParameters | None = None) -> list[Path]:
    """Write ``path`` (Markdown), its figures beside it (``<stem>_pareto.png``,
    ``<stem>_scatter_matrix.png``), the interactive page ``<stem>.html`` of the Pareto front
    (:mod:`~paminsa_pin.study.page`) and the front's parameter files ``designs/<design_id>.toml``
    (``base``: the study's base, default the paper's); returns the files written."""
    from .page import write_page

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figures = {"pareto": pareto_figure(table), "scatter_matrix": scatter_matrix_figure(table)}
    files = []
    for name, fig in figures.items():
        files.append(path.with_name(f"{path.stem}_{name}.png"))
        fig.savefig(files[-1], dpi=110)
    counts = table["status"].value_counts()
    pose = table.attrs.get("pose_sample", {})
    lines = [f"# {title}", "",
             f"{len(table)} designs: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in ("ok", "invalid", "failed"))
             + (f"; pose sample: {pose['n']} poses of the regular test region, seed {pose['seed']}." if pose else "."),
             "", "## Pareto front", "", f"![Pareto front]({files[0].name})", "",
             f"To explore it point by point: [{path.stem}.html]({path.stem}.html) (the front's parameter "
             "files are in designs/).", "",
             ("Best designs (Pareto front of max static torque, peak dynamic torque and moving mass, "
              "lowest peak dynamic torque first):"), "", *_markdown_table(best_designs(table)), "",
             "## Scatter matrix", "", f"![scatter matrix]({files[1].name})", ""]
    bad = table[table["status"] != "ok"]
    if len(bad):
        lines += ["## Designs not evaluated", "", *_markdown_table(bad[["design_id", "status", "error"]].head(20)), ""]
    path.write_text("\n".join(lines))
    pages = write_page(path.with_suffix(".html"), table, OBJECTIVES, pareto_front(table).to_numpy(),
                       base=base or PaminsaParameters.paper(), title=title)
    return [path, *files, *pages]
