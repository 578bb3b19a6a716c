"""Sphinx configuration of the sleigh-mj documentation.

Build: ``python -m sphinx -W -b html docs docs/_build/html`` (``pip install -e '.[docs]'``).
The gallery (``examples/*.py``) is executed by the build; ``SLEIGH_MJ_EXAMPLES=small``
runs every example at its small size (what CI builds), the default ``full`` at the size
its text documents.  The command-line pages and the tables of parameter ranges, limits,
presets, regimes and exit statuses are generated from the code at build time
(``docs/_ext/sleigh_docs.py``).
"""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("MUJOCO_GL", "egl")

import sleigh_mj  # noqa: E402

project = "sleigh-mj"
author = "the sleigh-mj authors"
copyright = "the sleigh-mj authors, Apache-2.0"
release = version = sleigh_mj.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "sleigh_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_generated", "auto_examples/*.ipynb", "auto_examples/*.py", "**.zip"]
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]

# the API pages list their objects by hand (tests/test_docs.py checks them against __all__)
autosummary_generate = False
autodoc_default_options = {"members": False}
autodoc_typehints = "none"
autodoc_mock_imports: list[str] = []
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
# numpydoc's validation of the public API's docstrings: every object has one, its
# Parameters name its real arguments in "name : type" form, and the Returns and Yields
# sections are there and well formed (a warning fails the build under -W)
numpydoc_validation_checks = {"GL08", "PR02", "PR10", "YD01", "RT02", "RT04", "PR08"}

html_theme = "pydata_sphinx_theme"
html_title = f"sleigh-mj {release}"
html_static_path = ["_static"]
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_show_sourcelink = False

# the gallery: every example is executed; SLEIGH_MJ_EXAMPLES=small (CI) runs them small
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "abort_on_example_error": True,
    "backreferences_dir": None,
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "within_subsection_order": "FileNameSortKey",
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "plot_gallery": "True",
}
