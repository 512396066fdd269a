"""Sphinx configuration of the saltation docs (built by the tests with warnings as errors)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

project = "saltation"
author = "saltation developers"
copyright = "saltation developers, BSD-3-Clause"
try:
    from saltation import __version__ as release
except ImportError:  # pragma: no cover - docs built without the package
    release = "unknown"
version = release

extensions = [
    "myst_nb",  # Markdown pages (MyST) and the executed tutorial notebook
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "images/*.md"]
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3

# The tutorial is executed on every build, and a cell that raises fails the build.
# Nothing is cached: a cached result could hide an error.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 120
nb_execution_show_tb = True

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False
# "Attributes" sections as fields of the class: the dataclass fields are documented once.
napoleon_use_ivar = True

# Short names in numpy docstrings ("name : str") resolve to several attributes of that name
# across the package; the ambiguity is harmless for the reader, so only that warning is silenced.
suppress_warnings = ["ref.python"]

html_theme = "alabaster"
html_title = f"saltation {release}"
html_static_path: list[str] = []
