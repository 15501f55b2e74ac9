"""Sphinx configuration of the paminsa-pin documentation (Markdown pages via MyST, API by autodoc).

Build: ``sphinx-build -W -b html docs docs/_build/html`` (warnings are errors; ``.ci/run`` does it).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # the source tree, also when the package is not installed

import paminsa_pin  # noqa: E402  (after the path: the source tree first)

project = "paminsa-pin"
author = "paminsa-pin developers"
release = paminsa_pin.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "README.md"]
templates_path = ["_templates"]

# Markdown: GitHub-style heading anchors so that links such as machine.md#leg-planes resolve in
# Sphinx as they do on GitHub; $…$ maths is not used (the pages use Unicode, as the README does).
myst_heading_anchors = 3
myst_enable_extensions = ["deflist"]

# API reference: one page per module, generated from the list in api.md (docs/_api/, not committed).
autosummary_generate = True
autosummary_imported_members = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented"
# A package that re-exports names in __all__ (paminsa_pin.paper, paminsa_pin.study) shows its
# docstring only: every object is documented once, in the module that defines it, so that
# cross-references are never ambiguous.
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
# The docstrings are numpydoc style; Napoleon reads them. Attributes become :ivar: fields, so a
# dataclass field documented in its class docstring is not described twice.
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True
napoleon_use_rtype = False
# Type names in docstrings ("array_like", "(N, 4)", "pinocchio.Model") are prose, not targets.
nitpicky = False

html_theme = "alabaster"
html_title = f"paminsa-pin {release}"
html_static_path: list[str] = []


# ---------------------------------------------------------------------------- docstrings
# The docstrings write |x| for absolute values and norms (|P8P5|, |τ|, |q_a − q_a,ref|), which
# reStructuredText would read as substitutions. Outside literal blocks and ``inline literals``
# every | is escaped before the docstring is parsed; nothing else is changed.
_INLINE_LITERAL = re.compile(r"(``.+?``)")


def _escape_bars(line: str) -> str:
    parts = _INLINE_LITERAL.split(line)
    return "".join(p if p.startswith("``") else p.replace("|", r"\|") for p in parts)


def escape_absolute_values(app, what, name, obj, options, lines: list[str]) -> None:
    literal_indent: int | None = None  # indentation of the paragraph that opened a literal block
    for i, line in enumerate(lines):
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if not line.strip() or indent > literal_indent:
                continue
            literal_indent = None
        if line.lstrip().startswith(">>>"):
            continue
        lines[i] = _escape_bars(line)
        if line.rstrip().endswith("::"):
            literal_indent = indent


# ---------------------------------------------------------------------------- README links
# The pages link to ../README.md so that they work on GitHub; in the HTML the README is the page
# readme.md (it includes ../README.md), so those links are pointed at it.
def readme_links(app, docname: str, source: list[str]) -> None:
    source[0] = source[0].replace("](../README.md", "](readme.md")


def setup(app) -> None:
    app.connect("autodoc-process-docstring", escape_absolute_values)
    app.connect("source-read", readme_links)
