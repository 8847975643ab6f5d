"""Sphinx configuration of the tapgrowth documentation site (``python docs/build.py``).

Why Sphinx (rather than MkDocs) is said in docs/development.md, "The documentation site".
The pages are the Markdown files of docs/ (MyST); ``docs/reference/`` is generated at each
build by ``docs/_ext/tapgrowth_sphinx.py`` (the CLI and API references, the examples, the
figures) and is not in git.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import tapgrowth  # noqa: E402

project = "tapgrowth"
author = "tapgrowth developers"
copyright = "tapgrowth developers, MIT licence"
version = release = tapgrowth.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "tapgrowth_sphinx",
]

# "--static-force" stays two hyphens in the help texts and pages (no en dash, no curly quotes)
smartquotes = False

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_ext", "examples", "img/README*"]
# the site must build offline: no intersphinx inventories, no remote images
nitpicky = False

# MyST: GitHub-style Markdown as the pages are written (tables, ``` fences, heading anchors
# for page.md#section links)
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 4

# autodoc: members in source order, the signature's annotations kept as written
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
autodoc_default_options = {"undoc-members": False}
napoleon_numpy_docstring = True
napoleon_google_docstring = False

html_theme = "furo"
html_title = f"tapgrowth {release}"
html_static_path = ["_static"]
html_css_files = ["tapgrowth.css"]
html_last_updated_fmt = None
html_copy_source = False
html_show_sourcelink = False
# furo loads no web font; no math on any page, so no MathJax (remote assets fail the build)

# the "Attributes" sections of the dataclasses as fields of the class, not a second
# description of each field beside autodoc's
napoleon_use_ivar = True
# a parameter's type as written ("path : path", "x : float"), not a cross-reference that the
# Python domain would resolve to any attribute named path or x
napoleon_use_param = False
napoleon_use_rtype = False
# Two docstrings name a type by an attribute-like word (tapgrowth.analysis.fitting.PARAMETERS:
# "parameters"; tapgrowth.io.jpk: "x"), which the Python domain finds on several classes
# ("more than one target found", ref.python): Sphinx links one of them. Silenced here rather than
# edited in the package in this change; with nitpicky off, no other ref.python warning arises.
suppress_warnings = ["ref.python"]
