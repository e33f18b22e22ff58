"""Sphinx configuration of the bearing-crosscheck documentation site.

Build: ``make -C docs html`` (or ``.venv/bin/sphinx-build -E -W --keep-going -b html docs docs/_build/html``),
then open docs/_build/html/index.html.  The generated pages (docs/_generated/, git-ignored) are
written by `generate.generate` when the builder starts, and myst-nb executes the four notebooks
on every build (``nb_execution_mode = "force"``), so the site shows what the code on this
checkout computes.
"""

from __future__ import annotations

import importlib.util
import os
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
for path in (str(DOCS), str(ROOT)):
    if path not in sys.path:
        sys.path.insert(0, path)
# The notebooks' kernels are child processes: they import this checkout, like tests/test_notebooks.py.
os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else []))
os.environ.setdefault("MPLBACKEND", "agg")

import generate  # noqa: E402  (docs/generate.py)
from tests.kernel_replies import poll_kernel_replies_in_short_steps  # noqa: E402

poll_kernel_replies_in_short_steps()

project = "bearing-crosscheck"
author = "the bearing-crosscheck developers"
copyright = "the bearing-crosscheck developers"
try:
    from importlib.metadata import version as _version

    release = _version("bearing-crosscheck")
except Exception:  # not installed: the site still builds from the checkout
    release = ""

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_copybutton",
]
# MathJax from the package, not a CDN, so that the site renders its equations offline too.
if importlib.util.find_spec("sphinx-mathjax-offline") is not None:
    extensions.append("sphinx-mathjax-offline")

exclude_patterns = ["_build", "*.py", "_generated/extra", "_generated/fragments", "Thumbs.db", ".DS_Store", "**/.ipynb_checkpoints"]
html_extra_path = ["_generated/extra"]  # the committed reports' HTML, figures and JSON, as they are
(DOCS / "_generated" / "extra").mkdir(parents=True, exist_ok=True)  # Sphinx checks it exists before the generator runs
suppress_warnings: list[str] = []

# --------------------------------------------------------------------------- MyST and myst-nb
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist", "attrs_inline"]
myst_heading_anchors = 4
myst_dmath_double_inline = True
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
nb_execution_mode = "force"  # every build runs the notebooks on the code of this checkout
nb_execution_timeout = 120  # s per cell (the slowest takes a few seconds; each notebook 10-30 s in all)
nb_execution_raise_on_error = True  # a failing cell fails the build
nb_execution_show_tb = True
nb_merge_streams = True
nb_kernel_rgx_aliases = {".*": "python3"}  # the kernel of the Python running Sphinx (ipykernel's own spec)
nb_ipywidgets_js: dict = {}  # no widget JavaScript from a CDN: sliders need a kernel anyway (the notebooks say so)
nb_mime_priority_overrides = [("html", "application/vnd.jupyter.widget-view+json", None)]

# --------------------------------------------------------------------------- autodoc
# The type hints in the signatures, one parameter a line when a signature is long (the docstrings are
# prose, not :param: fields, so a "description" list would repeat every parameter without a word on it).
autodoc_typehints = "signature"
autodoc_typehints_format = "short"
python_maximum_signature_line_length = 88
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_type_aliases: dict[str, str] = {}
default_role = "py:obj"  # `name` in a docstring links to it where it is documented (plain code otherwise)
add_module_names = False
python_display_short_literal_types = True

# --------------------------------------------------------------------------- HTML
html_theme = "pydata_sphinx_theme"
html_title = "bearing-crosscheck"
html_favicon = "_static/favicon.svg"
html_context = {"default_mode": "auto"}  # the theme's light/dark switch starts from the reader's preference
html_static_path = ["_static"]
html_css_files = ["custom.css"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 7,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"index": [], "getting-started": []}
html_show_sourcelink = False
html_copy_source = False
html_last_updated_fmt = None

linkcheck_ignore = [r"https?://.*"]  # the test checks the site's own links; the web is not part of a build


_LITERAL = re.compile(r"(``.+?``)")


def plain_text_docstring(app, what, name, obj, options, lines) -> None:
    """Make two plain-text habits of this code's docstrings valid reStructuredText: ``|x|`` (an absolute
    value, which reST reads as a substitution) and ```Name`s`` (a plural, which reST reads as an
    unterminated reference).  Inline literals are left alone; any other reST error stays a warning."""
    for i, line in enumerate(lines):
        parts = _LITERAL.split(line)
        for j in range(0, len(parts), 2):  # the even parts are outside ``literals``
            parts[j] = re.sub(r"(?<!\\)\|", r"\\|", parts[j])
            parts[j] = re.sub(r"(`[^`\s][^`]*`)(?=[A-Za-z0-9])", r"\1\\ ", parts[j])
            if j and parts[j][:1].isalnum():  # ``literal``s
                parts[j] = "\\ " + parts[j]
        lines[i] = "".join(parts)


def static_sliders(app, doctree) -> None:
    """A slider's output has no kernel behind it on these pages: instead of its text form
    (``interactive(children=(IntSlider(...``) say so, in the words of the notebooks' own note."""
    from docutils import nodes

    for block in list(doctree.findall(nodes.literal_block)):
        if "text_plain" in block.get("classes", []) and block.astext().startswith("interactive(children="):
            note = nodes.paragraph(classes=["static-slider"])
            note += nodes.emphasis(text="A slider here in Jupyter: on this page it does nothing (no kernel), "
                                        "and the figure above is its default view.")
            block.replace_self(note)


def _generate(app) -> None:
    from sphinx.util import logging

    written = generate.generate()
    logging.getLogger(__name__).info(f"docs/generate.py: {len(written)} generated files written or changed")


def setup(app):
    app.connect("builder-inited", _generate)
    app.connect("autodoc-process-docstring", plain_text_docstring)
    app.connect("doctree-read", static_sliders)
