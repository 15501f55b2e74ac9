"""Run the paminsa_pin benchmarks: ``python benchmarks/run.py [--quick] [--out results.json] [--page]``.

Writes the JSON results and a Markdown table next to it (same name, ``.md``) and prints the table;
``--page`` also writes the table into the benchmarks page ``docs/benchmarks.md`` (between its markers).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness

PAGE = Path(__file__).resolve().parent.parent / "docs" / "benchmarks.md"
BEGIN, END = "<!-- benchmarks/results.md begins -->", "<!-- benchmarks/results.md ends -->"


def page_block(text: str) -> str:
    """The benchmarks page's copy of the results table (between the markers)."""
    if BEGIN not in text or END not in text:
        raise ValueError(f"the page has no {BEGIN} ... {END} block")
    return text[text.index(BEGIN) + len(BEGIN):text.index(END)].strip("\n")


def table_body(md: str) -> str:
    """results.md without its title line: what the benchmarks page carries."""
    return md.split("\n", 1)[1].strip("\n")


def update_page(md: str, path: Path = PAGE) -> None:
    text = path.read_text()
    page_block(text)  # raises without the markers
    head, tail = text.split(BEGIN)[0], text.split(END)[1]
    path.write_text(f"{head}{BEGIN}\n{table_body(md)}\n{END}{tail}")


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="few repetitions, small N, no memory item")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results.json"))
    ap.add_argument("--skip", nargs="*", default=(), choices=[k for k, _ in harness.ITEMS])
    ap.add_argument("--page", action="store_true", help="also write the table into docs/benchmarks.md")
    args = ap.parse_args(argv)
    res = harness.run(quick=args.quick, skip=set(args.skip), log=lambda s: print(s, file=sys.stderr))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2, allow_nan=True) + "\n")
    md = harness.markdown(res)
    out.with_suffix(".md").write_text(md)
    if args.page:
        update_page(md)
    print(md)
    return res


if __name__ == "__main__":
    main()
