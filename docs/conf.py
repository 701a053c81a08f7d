"""Sphinx configuration: API pages from the docstrings, a gallery of examples/.

Build with ``python -m sphinx -W -b html docs docs/_build/html`` (warnings are
errors, as in ``.ci/run``).
"""

import matplotlib

import pollenpde

matplotlib.use("Agg")

project = "pollenpde"
author = "pollenpde developers"
release = version = pollenpde.__version__
extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
    "myst_parser",  # the user guide and the model are Markdown
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.md"]
myst_heading_anchors = 4  # GitHub's anchors of headings, so links like model.md#part-4 resolve
myst_enable_extensions = ["dollarmath"]
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
autosummary_generate = True
napoleon_google_docstring = True
napoleon_numpy_docstring = False
html_theme = "alabaster"
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"\.py$",  # run every example
    "download_all_examples": False,
    "remove_config_comments": True,
}
templates_path = ["_templates"]
