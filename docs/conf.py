"""Sphinx configuration of the impedance-switching documentation.

Build from the repository root (warnings are errors)::

    python -m pip install ".[test,robot,docs]"
    python -m sphinx -W -b html docs docs/_build/html

At build time ``_ext/impswitch_docs.py`` writes the API pages from the packages' ``__all__``
(``api/generated/``) and the findings of the paper from :func:`proofs.render_errata`
(``generated/``), and sphinx-gallery runs the tutorials of ``tutorials/`` (``auto_tutorials/``).

The built site needs no network: the math is typeset by the copy of MathJax that
``sphinx-mathjax-offline`` puts in ``_static/mathjax/`` (``tests/test_docs.py`` opens the theory and
findings pages with every outside request blocked).
"""

from __future__ import annotations

import os
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(ROOT))  # the checkout's packages win over an installed copy
os.environ.setdefault("MPLBACKEND", "Agg")  # the tutorials draw without a display

import matplotlib  # noqa: E402

matplotlib.use("Agg")

project = "impedance-switching"
author = "impedance-switching contributors"
copyright = "the impedance-switching contributors (MIT licence)"  # noqa: A001
try:
    release = version("impedance-switching")
except PackageNotFoundError:  # a checkout that was never installed
    release = "0.1.0"
version = release  # noqa: F811

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",  # MathJax 3 copied into _static/mathjax: the math renders without a network
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "impswitch_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
# tutorials/: the gallery's sources (sphinx-gallery renders them into auto_tutorials/); generated/: pages
# written by _ext/impswitch_docs.py that other pages include
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "tutorials", "generated"]
templates_path = ["_templates"]

# -- Markdown (MyST) -------------------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# -- API reference ---------------------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "signature"
autodoc_member_order = "bysource"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True  # an ``Attributes`` section is a field list, not a second description of the member
napoleon_use_rtype = False


def _filename_map() -> dict[str, str]:
    from impswitch_docs import FILENAME_MAP

    return dict(FILENAME_MAP)


autosummary_filename_map = _filename_map()

# -- tutorials (sphinx-gallery) ----------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "tutorials",
    "gallery_dirs": "auto_tutorials",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "image_scrapers": ("matplotlib",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "backreferences_dir": None,
    "show_memory": False,
    "min_reported_time": 0,
}

# -- HTML --------------------------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"impedance-switching {release}"
html_static_path = ["_static"]
html_css_files = ["code.css"]  # code blocks wrap rather than overflow the page
pygments_style = "sphinx"
