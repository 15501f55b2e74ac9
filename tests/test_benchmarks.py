"""The benchmark harness runs in quick mode and writes a well-formed report (values not checked)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

RUN = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"
MACHINE_KEYS = {"platform", "cpu", "cores", "python", "numpy", "pinocchio", "date"}
ITEM_KEYS = {"name", "value", "unit", "ratio", "target", "met"}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "results.json"
    # A hang guard, not a speed check: on an empty numba cache (a fresh clone) the run first
    # compiles every kernel (about 80 s in all on a quiet 2-core machine, twice that loaded).
    p = subprocess.run([sys.executable, str(RUN), "--quick", "--out", str(out)], capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stderr[-2000:]
    return out, p.stdout


def test_json_schema(results):
    out, _ = results
    res = json.loads(out.read_text())
    assert set(res["machine"]) >= MACHINE_KEYS
    assert res["quick"] is True
    items = [it for it in res["items"] if "skipped" not in it]
    assert len(items) >= 8
    groups = {it["group"] for it in items}
    assert {"inverse_dynamics", "statics", "paper_model", "inverse_geometry", "simulation", "context",
            "naive"} <= groups
    assert not {"memory", "startup", "compilation"} & groups  # skipped in quick mode (whole processes)
    for it in items:
        assert set(it) >= ITEM_KEYS, it
        assert isinstance(it["name"], str) and isinstance(it["unit"], str)
        assert isinstance(it["ratio"], float) and math.isfinite(it["ratio"]) and it["ratio"] > 0, it
        assert math.isfinite(it["value"]), it
        if it["target"] is None:
            assert it["met"] is None
        else:
            assert isinstance(it["met"], bool)


def test_markdown_table(results):
    out, stdout = results
    md = out.with_suffix(".md").read_text()
    assert "| item | value | unit | ratio |" in md
    assert md.strip() == stdout.strip()


def test_page_carries_the_committed_results():
    """The benchmarks page's table is the committed ``benchmarks/results.md`` (``run.py --page``)."""
    sys.path.insert(0, str(RUN.parent))
    import run

    committed = (RUN.parent / "results.md").read_text()
    assert run.page_block(run.PAGE.read_text()) == run.table_body(committed)
    res = json.loads((RUN.parent / "results.json").read_text())
    assert res["quick"] is False  # the published numbers come from a full run


def test_update_page_replaces_only_the_block(tmp_path):
    sys.path.insert(0, str(RUN.parent))
    import run

    page = tmp_path / "benchmarks.md"
    page.write_text(f"# title\n\nbefore\n{run.BEGIN}\nold table\n{run.END}\nafter\n")
    run.update_page("# paminsa_pin benchmarks\n\nmachine line\n\n| item |\n", page)
    assert page.read_text() == f"# title\n\nbefore\n{run.BEGIN}\nmachine line\n\n| item |\n{run.END}\nafter\n"
    page.write_text("no markers\n")
    with pytest.raises(ValueError, match=r"no <!-- benchmarks/results\.md begins -->"):
        run.update_page("# t\nx\n", page)
    assert page.read_text() == "no markers\n"
