"""Sphinx configuration of the compendium's book. Built by ``book/build.py`` (``make book``)
from a staged copy of this folder plus the executed notebooks; nothing is executed and
nothing is downloaded at build time, nor when a page is read (MathJax and plotly.js are
served from the book's own ``_static``)."""

import html
import json
import re
from pathlib import Path

from sphinx.search import languages
from sphinx.search.en import SearchEnglish

project = "gam — Minimal Contact Gripper, reproduced"
author = "gam compendium"
copyright = "2026, the gam compendium; thesis © 2025 C. R. Chintakindi"

extensions = ["myst_nb", "sphinx.ext.mathjax"]

# The notebooks were executed by `make notebooks` (papermill); the book only renders them.
nb_execution_mode = "off"
nb_output_stderr = "remove"
nb_merge_streams = True
# Markdown a cell displays (findings, sentences with numbers) is MyST too: its $…$ is maths.
nb_render_markdown_format = "myst"
myst_enable_extensions = ["colon_fence", "deflist", "dollarmath", "amsmath"]
myst_dmath_double_inline = True
myst_heading_anchors = 3

# MathJax 2 from the jupyter-server-mathjax package, copied into _static/mathjax by build.py;
# SVG output needs no web fonts and prints as drawn. Only the maths Sphinx marks is typeset
# (a "$" in a table or a code cell stays a dollar).
mathjax_path = "mathjax/MathJax.js"
mathjax2_config = {
    "jax": ["input/TeX", "output/SVG"],
    "extensions": ["tex2jax.js"],
    "TeX": {"extensions": ["AMSmath.js", "AMSsymbols.js", "noErrors.js", "noUndefined.js"]},
    "tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]],
                "processEscapes": True, "ignoreClass": "document", "processClass": "math"},
    "showMathMenu": False, "messageStyle": "none",
}

exclude_patterns = [".doctrees", ".linkcheck", "html", "jupyter_execute",
                    "**/.ipynb_checkpoints", "_screenshots", "_extra",
                    "_ledger_summary.md", "_pdf_link.md"]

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
html_js_files = ["gam.js"]
# The downloads (notebooks, tables, figures, ledger.csv, the PDF), staged by build.py.
html_extra_path = ["_extra"]
html_show_sourcelink = False
html_show_sphinx = False
html_copy_source = False
html_last_updated_fmt = None
html_title = "gam — Minimal Contact Gripper, reproduced"

# `-b linkcheck` checks local links only: nothing may be fetched from the network.
linkcheck_ignore = [r"^https?://", r"^mailto:"]


class NumberSearch(SearchEnglish):
    """English search that keeps a decimal number one word, so searching 0.3462 finds the pages
    that print it (the default splits it into "0" and "3462" and drops both as digits)."""

    _word_re = re.compile(r"\d+(?:\.\d+)+|\w+")
    js_splitter_code = r"""
function splitQuery(query) {
  return query.match(/\d+(?:\.\d+)+|[\p{Letter}\p{Number}_\p{Emoji_Presentation}]+/gu) || [];
}
"""


languages["en"] = NumberSearch

#: What build.py computed for the pages: the build stamp, and per notebook page its
#: downloads and the command that regenerates it.
_META = Path(__file__).with_name("_book.json")


def _page_header(meta: dict, page: dict) -> str:
    tables = " ".join(f'<a href="{html.escape(t["href"])}" download>{html.escape(t["name"])}</a>'
                      for t in page["tables"]) or "none"
    return (
        '<div class="page-meta" id="page-meta">'
        f'<span>Download <a href="{html.escape(page["notebook"])}" download>this notebook '
        f'(.ipynb)</a></span> · <span>its tables (.csv): {tables}</span><br>'
        f'<span>Regenerate: <code>{html.escape(page["command"])}</code></span> · '
        '<button type="button" class="toggle-code" aria-pressed="false">show all code</button>'
        "</div>")


def _stamp(meta: dict) -> str:
    s = meta["stamp"]
    return ('<p class="build-stamp" id="build-stamp">Built from commit '
            f'<code>{html.escape(s["commit"])}</code> ({html.escape(s["date"])}), '
            f'environment.txt sha256 <code>{html.escape(s["environment"])}</code>.</p>')


def _add_page_meta(app, pagename, templatename, context, doctree):
    if "body" not in context or not _META.exists():
        return
    meta = json.loads(_META.read_text(encoding="utf-8"))
    page = meta["pages"].get(pagename)
    head = _page_header(meta, page) if page else ""
    context["body"] = head + context["body"] + _stamp(meta)


def setup(app):
    app.connect("html-page-context", _add_page_meta)
