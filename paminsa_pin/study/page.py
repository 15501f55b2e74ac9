"""The page to explore a study's or an optimisation's result: one self-contained HTML file.

The page (plotly, its JavaScript embedded: it opens offline) shows the front in 2-D (the first
two objectives; every feasible design in grey, the infeasible ones as crosses) and, with three
objectives or more, in 3-D, a parallel-coordinates view of the front (design variables, then
objectives), the hypervolume per generation of an optimisation, and the front's designs in a
table linking to their parameter files. Hovering over a point shows its design id, variables
and metrics. Each front design's parameter set (counterweights included) is written as
``designs/<design_id>.toml`` beside the page, for ``paminsa report --params``.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..parameters import PaminsaParameters
from . import design as _design
from .columns import label, variables
from .design import BALANCE
from .metrics import METRICS

#: the ids of the page's plots (tests read them)
PLOT_IDS = ("front-2d", "front-3d", "parallel", "hypervolume")
_FRONT_COLOR, _OTHER_COLOR = "#d62728", "#9a9a9a"


def design_of(row: pd.Series, columns: Sequence[str]) -> dict:
    """The design dict a table row stands for (``balance`` ``"base"``: the base's counterweights, left out)."""
    out: dict = {}
    for name in columns:
        value = row[name]
        if name == BALANCE:
            if value != "base":
                out[name] = str(value)
        else:
            out[name] = float(value)
    return out


def write_designs(front: pd.DataFrame, base: PaminsaParameters, folder: str | Path) -> list[Path]:
    """Write each front design's resolved parameter set as ``folder/<design_id>.toml``; the files."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    columns = variables(front)
    files = []
    for _, row in front.iterrows():
        d = design_of(row, columns)
        if _design.design_id(d, base) != row["design_id"]:
            raise ValueError(f"row {row['design_id']} does not resolve to its own design id")
        path = folder / f"{row['design_id']}.toml"
        _design.resolve(d, base).to_toml(path)
        files.append(path)
    return files


def _hover(rows: pd.DataFrame, columns: Sequence[str]) -> list[str]:
    out = []
    for _, row in rows.iterrows():
        lines = [f"<b>{row['design_id']}</b>"]
        for c in columns:
            v = row[c]
            lines.append(f"{label(c)} = {v:.6g}" if isinstance(v, (float, np.floating)) else f"{label(c)} = {v}")
        out.append("<br>".join(lines))
    return out


def _numeric(rows: pd.DataFrame, column: str) -> list[float]:
    return [float(v) for v in rows[column].to_numpy(dtype=float, na_value=np.nan)]


def page_html(table: pd.DataFrame, objectives: Sequence[str], front_mask, *, feasible=None,
              hypervolume: Sequence[float] | None = None, title: str = "Design study",
              designs_dir: str | None = "designs", notes: Sequence[str] = ()) -> str:
    """The page's HTML text (see the module doc).

    ``objectives`` are metric names (a leading ``-``: maximised, shown as the metric itself);
    ``front_mask`` marks the front's rows of ``table``; ``feasible`` the feasible ones (default:
    the ``ok`` rows); ``hypervolume`` per generation (an optimisation's), or None.
    """
    import plotly.graph_objects as go
    import plotly.io as pio
    from plotly.offline import get_plotlyjs

    metrics = [o.lstrip("-") for o in objectives]
    front_mask = np.asarray(front_mask, dtype=bool)
    feasible = (table["status"] == "ok").to_numpy() if feasible is None else np.asarray(feasible, dtype=bool)
    front = table[front_mask]
    others = table[feasible & ~front_mask]
    infeasible = table[(table["status"] == "ok").to_numpy() & ~feasible]
    shown = [*variables(table), *[m for m in METRICS if m != "evaluation_s"]]
    divs: list[str] = []

    def add(fig, div_id: str, top: int = 60) -> None:
        fig.update_layout(template="plotly_white", margin={"l": 70, "r": 30, "t": top, "b": 60})
        divs.append(pio.to_html(fig, include_plotlyjs=False, full_html=False, div_id=div_id,
                                config={"displaylogo": False}))

    x, y = metrics[0], metrics[1] if len(metrics) > 1 else "moving_mass"
    fig = go.Figure()
    if len(infeasible):
        fig.add_trace(go.Scatter(x=_numeric(infeasible, x), y=_numeric(infeasible, y), mode="markers",
                                 name=f"infeasible ({len(infeasible)})", marker={"symbol": "x", "size": 6,
                                 "color": "#c7c7c7"}, hovertext=_hover(infeasible, shown), hoverinfo="text"))
    fig.add_trace(go.Scatter(x=_numeric(others, x), y=_numeric(others, y), mode="markers",
                             name=f"feasible, dominated ({len(others)})", marker={"size": 7, "color": _OTHER_COLOR},
                             hovertext=_hover(others, shown), hoverinfo="text"))
    fig.add_trace(go.Scatter(x=_numeric(front, x), y=_numeric(front, y), mode="markers",
                             name=f"Pareto front ({len(front)})", marker={"size": 11, "color": _FRONT_COLOR,
                             "line": {"width": 1, "color": "black"}}, hovertext=_hover(front, shown),
                             hoverinfo="text", meta="front"))
    fig.update_layout(title=f"Pareto front: {label(x)} against {label(y)}", xaxis_title=label(x),
                      yaxis_title=label(y), height=560)
    add(fig, "front-2d")

    if len(metrics) >= 3:
        z = metrics[2]
        fig = go.Figure([
            go.Scatter3d(x=_numeric(others, x), y=_numeric(others, y), z=_numeric(others, z), mode="markers",
                         name="feasible, dominated", marker={"size": 3, "color": _OTHER_COLOR},
                         hovertext=_hover(others, shown), hoverinfo="text"),
            go.Scatter3d(x=_numeric(front, x), y=_numeric(front, y), z=_numeric(front, z), mode="markers",
                         name="Pareto front", marker={"size": 5, "color": _FRONT_COLOR},
                         hovertext=_hover(front, shown), hoverinfo="text", meta="front")])
        fig.update_layout(title="Pareto front in 3-D", height=640,
                          scene={"xaxis_title": label(x), "yaxis_title": label(y), "zaxis_title": label(z)})
        add(fig, "front-3d")

    if len(front):
        dims = []
        for c in [*variables(table), *metrics]:
            if c == BALANCE:
                options = list(dict.fromkeys(table[BALANCE]))
                dims.append({"label": c, "values": [options.index(v) for v in front[c]],
                             "tickvals": list(range(len(options))), "ticktext": options})
            else:
                dims.append({"label": label(c), "values": _numeric(front, c)})
        fig = go.Figure(go.Parcoords(dimensions=dims, line={"color": _numeric(front, metrics[0]),
                                                            "colorscale": "Viridis", "showscale": True}))
        fig.update_layout(title="The front's designs: variables and objectives", height=500)
        add(fig, "parallel", top=110)

    if hypervolume is not None and len(hypervolume):
        fig = go.Figure(go.Scatter(x=list(range(len(hypervolume))), y=[float(h) for h in hypervolume],
                                   mode="lines+markers", name="hypervolume"))
        fig.update_layout(title="Hypervolume of the front per generation (normalised objectives)",
                          xaxis_title="generation", yaxis_title="hypervolume [1]", height=400)
        add(fig, "hypervolume")

    head = ["design_id", *variables(table), *metrics]
    cells = []
    for _, row in front.sort_values(metrics[0]).iterrows():
        tds = []
        for c in head:
            v = row[c]
            text = f"{v:.6g}" if isinstance(v, (float, np.floating)) else html.escape(str(v))
            if c == "design_id" and designs_dir is not None:
                text = f'<a href="{designs_dir}/{text}.toml">{text}</a>'
            tds.append(f"<td>{text}</td>")
        cells.append("<tr>" + "".join(tds) + "</tr>")
    counts = table["status"].value_counts()
    summary = (f"{len(table)} designs: {counts.get('ok', 0)} ok, {counts.get('invalid', 0)} invalid, "
               f"{counts.get('failed', 0)} failed; {int(feasible.sum())} feasible; {len(front)} on the front.")
    meta = json.dumps({"front_size": len(front), "objectives": list(objectives)})
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;margin:1.5em;max-width:1200px}}table{{border-collapse:collapse;font-size:90%}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}}</style>
<script type="text/javascript">{get_plotlyjs()}</script></head>
<body data-study='{html.escape(meta)}'>
<h1>{html.escape(title)}</h1>
<p>{html.escape(summary)}</p>
{"".join(f"<p>{html.escape(n)}</p>" for n in notes)}
{"".join(divs)}
<h2>The front's designs</h2>
<table><tr>{"".join(f"<th>{html.escape(label(c))}</th>" for c in head)}</tr>
{"".join(cells)}</table>
</body></html>
"""


def write_page(path: str | Path, table: pd.DataFrame, objectives: Sequence[str], front_mask, *,
               base: PaminsaParameters, feasible=None, hypervolume=None, title: str = "Design study",
               notes: Sequence[str] = ()) -> list[Path]:
    """Write the page ``path`` and the front's parameter files in ``designs/`` beside it; the files."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    front = table[np.asarray(front_mask, dtype=bool)]
    files = write_designs(front, base, path.parent / "designs")
    path.write_text(page_html(table, objectives, front_mask, feasible=feasible, hypervolume=hypervolume,
                              title=title, notes=notes), encoding="utf-8")
    return [path, *files]
