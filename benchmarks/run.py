"""Run the paminsa_pin benchmarks: ``python benchmarks/run.py [--quick] [--out results.json]``.

Writes the JSON results and a Markdown table next to it (same name, ``.md``) and prints the table.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness  # noqa: E402


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="few repetitions, small N, no memory item")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results.json"))
    ap.add_argument("--skip", nargs="*", default=(), choices=[k for k, _ in harness.ITEMS])
    args = ap.parse_args(argv)
    res = harness.run(quick=args.quick, skip=set(args.skip), log=lambda s: print(s, file=sys.stderr))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2, allow_nan=True) + "\n")
    md = harness.markdown(res)
    out.with_suffix(".md").write_text(md)
    print(md)
    return res


if __name__ == "__main__":
    main()
