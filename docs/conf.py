"""Sphinx configuration of the srah-ompl documentation: the design notes and the API reference.

Build with ``sphinx-build -W -b html docs docs/_build/html`` (``pip install -e .[docs]``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # document the source tree, not an installed copy
os.environ.setdefault("MPLBACKEND", "Agg")

project = "srah-ompl"
author = "the srah-ompl authors"
copyright = "the srah-ompl authors"
release = version = "0.1.0"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
templates_path: list[str] = []

# The API pages list their members with automodule; autosummary only draws the overview
# tables, so it writes no stub files.
autosummary_generate = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpy-style Parameters sections say the types
autodoc_default_options = {"show-inheritance": False}

# numpydoc renders our numpy-style sections; class members are already listed by autodoc,
# so numpydoc's own member tables (autosummary stubs without pages) are switched off.
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

myst_heading_anchors = 3

html_theme = "alabaster"
html_title = "srah-ompl"
