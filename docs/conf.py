"""Sphinx configuration of the segcore documentation (``make docs``; warnings are errors)."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

project = "segcore"
author = "segcore contributors"
copyright = "segcore contributors"
extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "gen_api.py"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
html_theme = "alabaster"
html_static_path: list[str] = []
nitpicky = False
suppress_warnings = ["myst.xref_missing"]


def _escape_bars(app, what, name, obj, options, lines):  # noqa: ARG001 - Sphinx's signature
    """Docstrings write absolute values as ``|F′|``; reST would read a substitution.

    Bars outside double-backtick literals are escaped.
    """
    for i, line in enumerate(lines):
        if "|" in line:
            parts = line.split("``")
            lines[i] = "``".join(
                p.replace("|", r"\|") if k % 2 == 0 else p for k, p in enumerate(parts)
            )


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars)
