"""Sphinx configuration of the compendium's book. Built by ``book/build.py`` (``make book``)
from a staged copy of this folder plus the executed notebooks; nothing is executed and
nothing is downloaded at build time."""

project = "gam — Minimal Contact Gripper, reproduced"
author = "gam compendium"
copyright = "2026, the gam compendium; thesis © 2025 C. R. Chintakindi"

extensions = ["myst_nb"]

# The notebooks were executed by `make notebooks` (papermill); the book only renders them.
nb_execution_mode = "off"
nb_output_stderr = "remove"
nb_merge_streams = True
# No dollarmath: rendering TeX would need MathJax from a CDN.
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

exclude_patterns = [".doctrees", ".linkcheck", "html", "jupyter_execute",
                    "**/.ipynb_checkpoints", "_screenshots",
                    "_ledger_summary.md"]

html_theme = "alabaster"
html_theme_options = {
    "page_width": "1180px",
    "sidebar_width": "250px",
    "fixed_sidebar": False,
    "show_relbars": True,
    "show_powered_by": False,
    "description": "A reproducible research compendium for C. R. Chintakindi's MSc thesis "
                   "(TU Delft, 2025)",
}
html_sidebars = {"**": ["about.html", "navigation.html", "relations.html", "searchbox.html"]}
html_static_path = ["_static"]
html_css_files = ["gam.css"]
html_show_sourcelink = False
html_show_sphinx = False
html_copy_source = False
html_last_updated_fmt = None
html_title = "gam — Minimal Contact Gripper, reproduced"

# `-b linkcheck` checks local links only: nothing may be fetched from the network.
linkcheck_ignore = [r"^https?://", r"^mailto:"]
