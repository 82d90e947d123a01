"""Build the compendium's HTML book from executed notebooks, without re-executing them.

    python book/build.py [--results results] [--out results/book] [--stage build/book-src]
                         [--linkcheck]

The Sphinx source tree is assembled in ``--stage`` (never in ``book/``, so that several builds
can run at once): the pages of ``book/`` as they are, every executed notebook
``<results>/notebooks/NN_*.ipynb`` (new notebooks are picked up by the glob toctree), the
data-format pages as MyST ``include`` directives of the READMEs in ``data/`` (their text is
read at build time, never copied), and the reproduction ledger page generated from
``<results>/ledger.csv``. The staged notebooks are prepared for a reader: code cells collapsed
(a toggle shows them), Python object reprs dropped, each saved figure shown with its number and
caption from ``book/figures.toml`` (and, for the wrench spaces, a rotatable plotly view of the
hulls notebook 02 wrote), and named anchors on the cells that write tables and figures, which
the ledger rows link to. The downloads (notebooks, tables, figures, ``ledger.csv``) go into the
book; ``--pdf`` also prints the whole book to one PDF with headless Chromium (no TeX).
The build runs with ``-W --keep-going``: any Sphinx warning (a
broken cross-reference, a missing image) fails it. ``--linkcheck`` also runs Sphinx' link
checker on local links only (nothing is fetched from the network).
"""

from __future__ import annotations

import argparse
import base64
import datetime
import hashlib
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pandas as pd
from sphinx.cmd.build import build_main

BOOK = Path(__file__).resolve().parent
ROOT = BOOK.parent
NOTEBOOK_GLOB = "[0-9][0-9]_*.ipynb"

#: Data-format pages: every README under data/, included (never copied) at build time.
DATA = ROOT / "data"


def format_pages() -> dict[str, Path]:
    """{page name: README}: "data" for data/README.md, the folder name for the others."""
    return {("data" if r.parent == DATA else "-".join(r.parent.relative_to(DATA).parts)): r
            for r in sorted(DATA.rglob("README.md"))}

#: Status -> (CSS class, what it means); the order is the legend's.
STATUSES = {
    "reproduced": ("ok", "the computed value matches the thesis within the tolerance"),
    "identified": ("ok", "matches from the thesis' printed inputs once identified (which input, "
                         "which subspace); nothing fitted"),
    "rounding": ("ok", "matches after the thesis' own rounding or truncation"),
    "check": ("info", "follows from other numbers the thesis prints (its arithmetic, its "
                      "program): a consistency check, not a reproduction"),
    "fitted": ("warn", "matched only by fitting parameters the thesis does not publish"),
    "differs-explained": ("warn", "differs from the thesis; the note says why"),
    "not-reproducible": ("bad", "cannot be reproduced from what the thesis publishes"),
    "other-inputs": ("info", "computed on inputs that are not the thesis'; not scored"),
}

_CHAPTER = re.compile(r"(?<![\w.])(A|\d+)\.\d|Chapter (\d+)")


def chapter_of(section: str) -> str:
    """The thesis chapter a ledger section belongs to: "Table 3.2" -> "Chapter 3",
    "Chapter 5" -> "Chapter 5", "A.2 step 6" -> "Appendix A", anything else -> "other"."""
    m = _CHAPTER.search(str(section))
    if not m:
        return "other"
    if m.group(2):
        return f"Chapter {m.group(2)}"
    return "Appendix A" if m.group(1) == "A" else f"Chapter {m.group(1)}"


def _cell(text) -> str:
    return "" if pd.isna(text) else html.escape(str(text))


def _row(r, targets: dict[str, str]) -> str:
    """One ledger row; ``targets`` maps a notebook stem to its page, and ``r["anchor"]`` (when
    set) is the id of the cell or section that computed the row."""
    status = str(r["status"])
    css = STATUSES.get(status, ("info", ""))[0]
    src = str(r.get("source", ""))
    anchor = str(r.get("anchor", "") or "")
    href = f"notebooks/{src}.html" + (f"#{anchor}" if anchor else "")
    link = (f'<a href="{html.escape(href)}" title="{html.escape(src)}'
            f'{" — " + html.escape(anchor) if anchor else ""}">'
            f'{html.escape(src.split("_")[0])}</a>' if src in targets else _cell(src))
    cells = [_cell(r["id"]), _cell(r["section"]), _cell(r["quantity"]), _cell(r["unit"]),
             _cell(r["thesis_value"]), _cell(r["computed_value"]), _cell(r["tolerance"]),
             f'<span class="status {css}">{html.escape(status)}</span>', _cell(r["note"]), link]
    rid = "row-" + re.sub(r"[^\w.-]+", "-", str(r["id"]))
    return (f'<tr id="{html.escape(rid)}" data-chapter="{html.escape(chapter_of(r["section"]))}" '
            f'data-status="{html.escape(status)}" data-notebook="{html.escape(src)}">'
            + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")


def _options(values) -> str:
    return "".join(f'<option value="{html.escape(v)}">{html.escape(v)}</option>' for v in values)


def ledger_page(ledger: pd.DataFrame, notebooks) -> str:
    """The ledger as a MyST page: a status legend, chapter/status/notebook filters (inline JS,
    no downloads) and one table row per ledger row, linked to the cell of the notebook page
    that computed it (``ledger["anchor"]``, when present)."""
    if "source" not in ledger:
        ledger = ledger.assign(source="")
    targets = {n: n for n in notebooks}
    chapters = sorted({chapter_of(s) for s in ledger["section"]},
                      key=lambda c: (c.startswith("Appendix"), c == "other", c))
    statuses = [s for s in STATUSES if s in set(ledger["status"])]
    statuses += sorted(set(ledger["status"]) - set(statuses))
    counts = ledger["status"].value_counts()
    legend = "".join(f'<li><a href="#status={html.escape(s)}"><span class="status '
                     f'{STATUSES.get(s, ("info", ""))[0]}">{html.escape(s)}</span></a> '
                     f'({counts[s]}) — {html.escape(STATUSES.get(s, ("", ""))[1])}</li>'
                     for s in statuses)
    head = ["id", "section", "quantity", "unit", "thesis", "computed", "tolerance", "status",
            "note", "notebook"]
    rows = "\n".join(_row(r, targets) for _, r in ledger.iterrows())
    sources = sorted({str(s) for s in ledger["source"] if str(s)})
    return LEDGER_TEMPLATE.format(
        n=len(ledger), legend=legend, chapters=_options(chapters), statuses=_options(statuses),
        notebooks=_options(sources),
        head="".join(f"<th>{h}</th>" for h in head), rows=rows)


LEDGER_TEMPLATE = """\
# Reproduction ledger

One row per numeric claim of the thesis ({n} rows, generated from `results/ledger.csv` when the
book was built): the thesis value, the value the compendium computes, the tolerance, and a
status. The thesis' numbers come from `data/thesis_values/*.csv`; each row links to the cell
of the notebook that computed it. The chapter is the thesis section the claim is made in, not
the notebook that checks it: notebook 01 computes the Appendix A.2 wrench matrix, so its rows
are under "Appendix A" (filter by notebook to see one notebook's rows). The table as data:
<a href="downloads/ledger.csv" download>ledger.csv</a>.

```{{raw}} html
<ul class="ledger-legend">{legend}</ul>
<form class="ledger-filter" onsubmit="return false">
  <label>chapter <select id="ledger-chapter"><option value="">all</option>{chapters}</select></label>
  <label>status <select id="ledger-status"><option value="">all</option>{statuses}</select></label>
  <label>notebook <select id="ledger-notebook"><option value="">all</option>{notebooks}</select></label>
  <label>search <input id="ledger-text" type="search" placeholder="id, quantity, note"></label>
  <span id="ledger-count"></span>
</form>
<div class="ledger-wrap">
<table id="ledger" class="ledger">
<thead><tr>{head}</tr></thead>
<tbody>
{rows}
<tr id="ledger-empty" class="ledger-empty" style="display: none"><td colspan="10">no rows match</td></tr>
</tbody>
</table>
</div>
<script>
(function () {{
  var rows = Array.prototype.slice.call(document.querySelectorAll("#ledger tbody tr[data-status]"));
  var ch = document.getElementById("ledger-chapter"), st = document.getElementById("ledger-status"),
      nb = document.getElementById("ledger-notebook"), empty = document.getElementById("ledger-empty"),
      tx = document.getElementById("ledger-text"), out = document.getElementById("ledger-count");
  function apply() {{
    var q = tx.value.toLowerCase(), shown = 0;
    rows.forEach(function (r) {{
      var ok = (!ch.value || r.dataset.chapter === ch.value) &&
               (!st.value || r.dataset.status === st.value) &&
               (!nb.value || r.dataset.notebook === nb.value) &&
               (!q || r.textContent.toLowerCase().indexOf(q) >= 0);
      r.style.display = ok ? "" : "none";
      if (ok) shown += 1;
    }});
    out.textContent = shown + " of " + rows.length + " rows";
    empty.style.display = shown ? "none" : "";
  }}
  // The filter lives in the address too (ledger.html#status=fitted&chapter=Chapter%204),
  // so a filtered view can be linked to and reloads as it was.
  function restore() {{
    var params = new URLSearchParams(location.hash.slice(1));
    ch.value = params.get("chapter") || "";
    st.value = params.get("status") || "";
    nb.value = params.get("notebook") || "";
    tx.value = params.get("q") || "";
    apply();
  }}
  window.addEventListener("hashchange", restore);
  function remember() {{
    var p = new URLSearchParams();
    if (ch.value) p.set("chapter", ch.value);
    if (st.value) p.set("status", st.value);
    if (nb.value) p.set("notebook", nb.value);
    if (tx.value) p.set("q", tx.value);
    history.replaceState(null, "", p.toString() ? "#" + p.toString() : location.pathname);
  }}
  [ch, st, nb, tx].forEach(function (e) {{
    e.addEventListener("input", function () {{ apply(); remember(); }});
  }});
  restore();
}})();
</script>
```
"""


def _status_links(statuses: pd.Series) -> str:
    counts = statuses.value_counts()
    order = [s for s in STATUSES if s in counts] + sorted(set(counts.index) - set(STATUSES))
    return ", ".join(f'<a href="ledger.html#status={s}">{counts[s]} {s}</a>' for s in order)


def _claims(ledger: pd.DataFrame) -> pd.DataFrame:
    """One row per claim (the collated ledger's ``claim`` column, gam.ledger.claim_of; the id
    where it is missing): its status, or "mixed" for a matrix whose cells differ."""
    claim = ledger["claim"] if "claim" in ledger else ledger["id"]
    per = ledger.assign(claim=claim.where(claim.astype(bool), ledger["id"]))
    out = per.groupby("claim", sort=True).agg(
        rows=("id", "size"), status=("status", lambda s: s.iloc[0] if s.nunique() == 1 else "mixed"))
    out["matrix"] = ~out.index.isin(ledger["id"])
    return out


def ledger_summary(ledger: pd.DataFrame) -> str:
    """Two counts, linked to the ledger page: claims per status (a printed matrix, entered cell
    by cell, is one claim) and rows per status."""
    claims = _claims(ledger)
    matrices = claims[claims["matrix"]]
    how = "".join(f" ({m}: {r.rows} cells, one claim)" for m, r in matrices.iterrows())
    return (f"The [reproduction ledger](ledger.md) scores {len(claims)} claims of the thesis"
            f"{how}: {_status_links(claims['status'])}. Row by row ({len(ledger)} rows, every "
            f"matrix cell its own): {_status_links(ledger['status'])}.\n")


def _named_by(stem: str, texts: dict[str, str]) -> str:
    """The notebook whose code names figure ``stem``: as a string literal, else as an
    f-string starting with the longest "_"-delimited prefix of it; "other" if none."""
    for key in [f'\\"{stem}\\"'] + [f'\\"{stem[:i + 1]}{{' for i in
                                        range(len(stem) - 1, 0, -1) if stem[i] == "_"]:
        hits = [s for s, t in texts.items() if key in t]
        if len(hits) == 1:
            return hits[0]
    return "other"


def figures_page(results: Path, notebooks: list[Path], captions: dict,
                 specs: dict[str, dict]) -> str:
    """Every saved figure (``<results>/figures/*.png``) on one page, numbered and captioned, in
    the thesis' order (book/figures.toml), each linking the notebook cell that drew it; a
    figure with no caption entry comes last, as "Figure ?". A figure with a rotatable view
    (``specs``) says that its notebook's page has it."""
    pngs = {p.stem: p for p in sorted((results / "figures").glob("*.png"))}
    owner = _owners(results, notebooks, "figures/*.png")
    metas = {stem: caption_for(stem, captions) for stem in pngs}
    order = list(captions)
    rank = {stem: next((k for k, key in enumerate(order)
                        if key == stem or ("{name}" in key and metas[stem] and
                                           caption_for(stem, {key: captions[key]}))), len(order))
            for stem in pngs}
    lines = ["# Figures", "",
             "Every figure the notebooks saved, numbered and in the thesis' order. A number that "
             "is the thesis' own marks the figure it regenerates; each image links its PDF, and "
             "each caption the notebook cell that drew it.", ""]
    part = None
    for stem in sorted(pngs, key=lambda s: (rank[s], s)):
        meta = metas[stem] or {"figure": stem, "number": "?", "caption": ""}
        p = str(meta["number"]).split(".")[0]
        if p != part:
            part = p
            lines += [f"## {PARTS.get(p, 'Figures without a caption entry')}", ""]
        src = owner.get(f"{stem}.png", "other")
        turn = " (and rotatable there)" if stem in specs else ""
        link = (f' <a class="fig-source" href="notebooks/{src}.html#fig-{stem}">drawn in '
                f'{src}</a>{turn}' if src != "other" else "")
        # the rotatable views stay on their notebook's page: each is a WebGL scene, and a
        # gallery of six of them is slow to open
        fig = figure_html(meta, pngs[stem], "")
        fig = fig.replace("</figcaption>", f"{link}</figcaption>")
        lines += ["```{raw} html", fig.replace(f'id="fig-{stem}"', f'id="gallery-{stem}"'),
                  "```", ""]
    if not pngs:
        lines.append("No figures were found in `results/figures/`.")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# Figures: numbers and captions (book/figures.toml), the notebook outputs they are, downloads.

#: Number, thesis figure and caption of every figure the notebooks save, keyed by file name
#: (a key with "{name}" stands for the figures of a user's own design); in reading order.
CAPTIONS = BOOK / "figures.toml"

#: The parts of the book a figure number's prefix names, in the gallery's order.
PARTS = {"3": "Chapter 3 — grasp analysis and plate shear", "4": "Chapter 4 — experiments",
         "A": "Appendix A.3 — the pick-and-place program", "D": "Beyond the thesis — GAM as a "
         "design tool", "R": "Beyond the thesis — robust GAM (sensitivity to positional errors, "
         "§2.3.3)"}


def load_captions(path: Path = CAPTIONS) -> dict[str, dict]:
    with open(path, "rb") as f:
        return tomllib.load(f)


def caption_for(stem: str, captions: dict[str, dict]) -> dict | None:
    """The caption entry of figure ``stem``, with "{name}" filled in for a pattern entry."""
    if stem in captions:
        return {**captions[stem], "figure": stem}
    for key, meta in captions.items():
        if "{name}" not in key:
            continue
        m = re.fullmatch(re.escape(key).replace(re.escape("{name}"), "(?P<name>.+)"), stem)
        if m:
            return {**{k: v.format(name=m["name"]) if isinstance(v, str) else v
                       for k, v in meta.items()}, "figure": stem}
    return None


def figure_label(meta: dict) -> str:
    """The figure's label: Figure 3.6 (thesis Fig. 3.6), or Figure 3.C1 (not in the thesis)."""
    thesis = meta.get("thesis")
    return f"Figure {meta['number']} " + (f"(thesis Fig. {thesis})" if thesis
                                           else "(not in the thesis)")


def _css_width(png: Path) -> int:
    """The width in CSS pixels at which ``png`` is shown at its saved size (figure inches ×
    96), so that a 150-dpi figure has 1.5 device pixels per CSS pixel."""
    from PIL import Image

    with Image.open(png) as im:
        dpi = float((im.info.get("dpi") or (96, 96))[0]) or 96.0
        return round(im.width * 96 / dpi)


def figure_html(meta: dict, png: Path, prefix: str, spec: dict | None = None) -> str:
    """A figure as a paper shows it: numbered, captioned (the caption is also the alt text),
    the image linking its PDF; with a rotatable plotly view above it when ``spec`` is given."""
    stem = meta["figure"]
    label, caption = figure_label(meta), meta["caption"]
    files = f"{prefix}downloads/figures/{stem}"
    alt = html.escape(f"{label} — {caption}", quote=True)
    view = ""
    if spec is not None:
        view = (f'<div class="gws-3d" id="gws3d-{stem}" data-spec="gws3d-data-{stem}" '
                f'role="img" aria-label="{alt} (rotatable)"></div>'
                f'<script type="application/json" id="gws3d-data-{stem}">'
                + json.dumps(spec, separators=(",", ":")).replace("</", "<\\/") + "</script>"
                '<p class="gws-3d-note">Rotatable view of the same hulls (drag to rotate, '
                "scroll to zoom; the static figure below is the one printed).</p>")
    return (f'<figure class="gam-figure" id="fig-{stem}">{view}'
            f'<a href="{files}.pdf" title="the PDF of {html.escape(label)}">'
            f'<img src="{files}.png" alt="{alt}" width="{_css_width(png)}"></a>'
            f'<figcaption><span class="fig-label">{html.escape(label)}</span> — '
            f'{html.escape(caption)} <span class="fig-files">(<a href="{files}.pdf">PDF</a>, '
            f'<a href="{files}.png">PNG</a>)</span></figcaption></figure>')


def _signature(png: bytes):
    """A small grey-scale thumbnail of a figure's inked area and its aspect ratio: the same
    figure saved at another resolution gives nearly the same one."""
    import io

    import numpy as np
    from PIL import Image, ImageOps

    with Image.open(io.BytesIO(png)) as im:
        g = im.convert("L")
        box = ImageOps.invert(g).getbbox() or (0, 0, g.width, g.height)
        g = g.crop(box)
        return g.width / max(g.height, 1), np.asarray(g.resize((48, 48), Image.BILINEAR),
                                                      dtype=float)


def match_figures(images: list[bytes], saved: dict[str, Path]) -> list[str | None]:
    """For each inline image of a notebook (in order), the saved figure it is (file stem), by
    the closest thumbnail of the same aspect ratio; None for an image no saved file matches."""
    import numpy as np

    sig_saved = {stem: _signature(p.read_bytes()) for stem, p in saved.items()}
    pairs = []
    for i, img in enumerate(images):
        a, t = _signature(img)
        for stem, (b, u) in sig_saved.items():
            if abs(a / b - 1) < 0.04:
                pairs.append((float(np.abs(t - u).mean()), i, stem))
    out: list[str | None] = [None] * len(images)
    used: set[str] = set()
    for d, i, stem in sorted(pairs):
        if d < 25 and out[i] is None and stem not in used:
            out[i], _ = stem, used.add(stem)
    return out


# --------------------------------------------------------------------------------------------
# Interactive wrench spaces: plotly figures of the hulls notebook 02 saved as JSON.

def projection_camera(axes, view, distance: float = 2.0) -> dict:
    """A plotly scene camera that shows a 2-D projection of a 3-D subspace: orthographic,
    looking along the axis not in ``view`` (two names of ``axes``), with ``view[0]`` pointing
    right and ``view[1]`` up, as in the static panel (eye = e0 × e1 · distance, up = e1)."""
    import numpy as np

    e = np.eye(3)
    e0, e1 = e[list(axes).index(view[0])], e[list(axes).index(view[1])]
    eye = np.cross(e0, e1) * distance
    return {"eye": dict(zip("xyz", map(float, eye), strict=True)),
            "up": dict(zip("xyz", map(float, e1), strict=True)),
            "center": {"x": 0.0, "y": 0.0, "z": 0.0},
            "projection": {"type": "orthographic"}}


def gws_spec(doc: dict) -> dict:
    """A plotly figure (as JSON-ready dict) of ``<figure>.json`` (gam.reports.gws.save_hull_data):
    per subspace the hull, the wrenches, the ε-ball, the failure direction, one legend."""
    import numpy as np
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    from gam.plotting.gws import BALL_COLOUR, HULL_COLOUR

    spaces = doc["subspaces"]
    fig = make_subplots(rows=1, cols=len(spaces), specs=[[{"type": "scene"}] * len(spaces)],
                        subplot_titles=[f"{doc['label']}: {s['subspace']}"
                                        + (f" on {s['view'][0]}–{s['view'][1]}" if "view" in s
                                           else "")
                                        + f", ε = {s['epsilon_N']:.4f} N" for s in spaces],
                        horizontal_spacing=0.02)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    for col, s in enumerate(spaces, start=1):
        P, T = np.asarray(s["points"], float), np.asarray(s["simplices"], int).reshape(-1, 3)
        first = col == 1
        if len(T):
            fig.add_trace(go.Mesh3d(x=P[:, 0], y=P[:, 1], z=P[:, 2], i=T[:, 0], j=T[:, 1],
                                    k=T[:, 2], color=HULL_COLOUR, opacity=0.25, flatshading=True,
                                    name="convex hull of the wrenches", legendgroup="hull",
                                    showlegend=first, hoverinfo="skip"), row=1, col=col)
        fig.add_trace(go.Scatter3d(x=P[:, 0], y=P[:, 1], z=P[:, 2], mode="markers",
                                   marker=dict(size=2.5, color="black"),
                                   name="wrenches (friction-cone rays)", legendgroup="pts",
                                   showlegend=first), row=1, col=col)
        eps = s["epsilon_N"]
        if eps > 0:
            fig.add_trace(go.Surface(x=eps * np.cos(u) * np.sin(v), y=eps * np.sin(u) * np.sin(v),
                                     z=eps * np.cos(v), colorscale=[[0, BALL_COLOUR],
                                                                    [1, BALL_COLOUR]],
                                     showscale=False, opacity=0.6, name="ε-ball (radius ε)",
                                     legendgroup="ball", showlegend=first, hoverinfo="name"),
                          row=1, col=col)
        d = np.asarray(s["failure_direction"], float)
        span = float(np.abs(P).max()) if len(P) else 1.0
        tip = d * max(abs(eps), 0.25 * span)
        fig.add_trace(go.Scatter3d(x=[0, tip[0]], y=[0, tip[1]], z=[0, tip[2]],
                                   mode="lines+markers", line=dict(color="black", width=6),
                                   marker=dict(size=[3, 6], symbol=["circle", "diamond"],
                                               color="black"),
                                   name="failure direction (from the origin)",
                                   legendgroup="dir", showlegend=first), row=1, col=col)
        # torques are divided by the torque scale R, as in the static figure
        t = [f"{a}/R (N)" if a.startswith("T") else f"{a} (N)" for a in s["axes"]]
        scene = dict(aspectmode="data", xaxis_title=t[0], yaxis_title=t[1], zaxis_title=t[2])
        if "view" in s:
            scene["camera"] = projection_camera(s["axes"], s["view"])
        fig.update_layout(**{f"scene{'' if col == 1 else col}": scene})
    fig.update_layout(height=520, margin=dict(l=0, r=0, t=40, b=0), template="plotly_white",
                      legend=dict(orientation="h", y=-0.02))
    return json.loads(fig.to_json())


# --------------------------------------------------------------------------------------------
# Notebooks prepared for a reader.

#: A Python object's repr, not a result: what a reader must not see in an output.
OBJECT_REPR = re.compile(r"PosixPath\(|WindowsPath\(| object at 0x[0-9a-fA-F]+|<Figure size|"
                         r"<IPython\.core|<matplotlib\.")
_REPR_START = re.compile(r"^\s*(?:[\[\(\{<]|[A-Za-z_][\w.]*\()")


def _text(x) -> str:
    return "".join(x) if isinstance(x, list) else str(x or "")


def is_object_repr(output: dict) -> bool:
    """An execute_result with nothing but a Python repr (a list of paths, of names, an
    object): the value a cell happens to end on, not something the notebook shows."""
    data = output.get("data", {})
    if output.get("output_type") != "execute_result" or set(data) - {"text/plain"}:
        return False
    text = _text(data.get("text/plain"))
    return bool(OBJECT_REPR.search(text) or _REPR_START.match(text))


#: The name of the table a ``write_table(df, results_dir, "name")`` call writes.
_WRITES = re.compile(r"""write_table\((?:[^"'()]|\([^()]*\))*?f?["']([\w{}]+)["']""")


def _slug(text: str) -> str:
    """The id docutils gives a section of this title (what the page's heading carries)."""
    from docutils.nodes import make_id

    return make_id(text)


def output_text(cell: dict) -> str:
    parts = []
    for o in cell.get("outputs", []):
        d = o.get("data", {})
        parts.append(_text(o.get("text", "")))
        for mime in ("text/markdown", "text/html", "text/plain"):
            if mime in d:
                parts.append(_text(d[mime]))
                break
    return re.sub(r"<[^>]+>", " ", "\n".join(parts))


def _numbers(text: str) -> list[str]:
    return re.findall(r"[-−]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)


def _shows(text: str, value: str) -> bool:
    """Whether ``text`` prints ``value`` (a ledger value) as it is or rounded, with at least
    three significant digits (so that "1" or "0.5" matches nothing by chance)."""
    try:
        v = float(value)
    except ValueError:
        return bool(value) and value in text
    for s in _numbers(text):
        digits = len(re.sub(r"[^\d]", "", s.split("e")[0]).lstrip("0"))
        if digits < 3:
            continue
        x = float(s.replace("−", "-"))
        dec = len(s.split("e")[0].split(".")[1]) if "." in s else 0
        if abs(x - v) <= 0.5 * 10 ** -dec * (1 + 1e-9) and (x != 0 or v == 0):
            return True
    return False


def prepare_notebook(nb_path: Path, out: Path, captions: dict, figures: dict[str, Path],
                     specs: dict[str, dict]) -> dict:
    """Write the reader's copy of executed notebook ``nb_path`` to ``out``; returns what it
    found: {"figures": [stem…], "unmatched": n, "anchors": {cell index: [ids]},
    "sections": {cell index: heading anchor}, "cells": [(index, output text)]}."""
    nb = json.loads(nb_path.read_text(encoding="utf-8"))
    cells = nb["cells"]
    images = [(i, j, base64.b64decode(_text(o["data"]["image/png"])))
              for i, c in enumerate(cells) for j, o in enumerate(c.get("outputs", []))
              if "image/png" in o.get("data", {})]
    stems = match_figures([b for _, _, b in images], figures)
    found: dict = {"figures": [], "unmatched": 0, "anchors": {}, "sections": {}, "cells": []}
    where = {(i, j): stem for (i, j, _), stem in zip(images, stems, strict=True)}
    section = ""
    new_cells = []
    for i, c in enumerate(cells):
        if c["cell_type"] == "markdown":
            for line in _text(c["source"]).splitlines():
                if line.startswith("#"):
                    section = _slug(line.lstrip("#").strip())
            new_cells.append(c)
            continue
        if c["cell_type"] != "code":
            new_cells.append(c)
            continue
        found["sections"][i] = section
        ids = [f"table-{t}" for t in _WRITES.findall(_text(c["source"])) if "{" not in t]
        outputs = []
        for j, o in enumerate(c.get("outputs", [])):
            if is_object_repr(o):
                continue
            stem = where.get((i, j))
            if stem is not None:
                meta = caption_for(stem, captions) or {"figure": stem, "number": "?",
                                                       "caption": ""}
                o = {"output_type": "display_data", "metadata": {}, "data": {
                    "text/html": figure_html(meta, figures[stem], "../", specs.get(stem)),
                    "text/plain": figure_label(meta)}}
                found["figures"].append(stem)
            elif "image/png" in o.get("data", {}):
                found["unmatched"] += 1
            outputs.append(o)
        c = {**c, "outputs": outputs}
        tags = c.setdefault("metadata", {}).setdefault("tags", [])
        if "hide-input" not in tags:
            tags.append("hide-input")
        found["cells"].append((i, output_text(c)))
        if ids:
            found["anchors"][i] = ids
            new_cells.append({"cell_type": "markdown", "metadata": {}, "source":
                              "".join(f'<span class="anchor" id="{a}"></span>' for a in ids)})
        new_cells.append(c)
    nb["cells"] = new_cells
    out.write_text(json.dumps(nb, ensure_ascii=False), encoding="utf-8")
    return found


def claim_target(row: dict, found: dict) -> str:
    """The anchor of the cell that computed ledger row ``row`` in its notebook: the first cell
    (not the final ledger cell) whose outputs name the row's id or print its computed value;
    its table anchor, else its section; else the section naming the row's thesis section."""
    cells = [(i, t) for i, t in found["cells"] if i != max(found["sections"], default=-1)]

    def anchor(i: int) -> str:
        return (found["anchors"].get(i) or [found["sections"].get(i) or ""])[0]

    for i, t in cells:
        if re.search(rf"(?<![\w.]){re.escape(str(row['id']))}(?![\w.])", t):
            return anchor(i)
    for i, t in cells:
        if _shows(t, str(row["computed_value"])):
            return anchor(i)
    sec = _slug(str(row.get("section", "")).split(" ")[0] + " " +
                " ".join(str(row.get("section", "")).split(" ")[1:2]))
    for i in found["sections"]:
        if sec and sec in found["sections"][i]:
            return found["sections"][i]
    last = max(found["sections"], default=None)
    return found["sections"].get(last, "") if last is not None else ""


def build_stamp() -> dict:
    """Commit, commit date and environment.txt's hash of the sources the book was built from."""
    def git(*args):
        try:
            return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True,
                                  text=True, timeout=30, check=True).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    commit = git("rev-parse", "--short=12", "HEAD") or "unknown"
    if commit != "unknown" and git("status", "--porcelain", "--untracked-files=no"):
        commit += " with uncommitted changes"
    date = git("log", "-1", "--format=%cs") or datetime.date.today().isoformat()
    env = hashlib.sha256((ROOT / "environment.txt").read_bytes()).hexdigest()[:16]
    return {"commit": commit, "date": date, "environment": env}


def _owners(results: Path, notebooks: list[Path], pattern: str) -> dict[str, str]:
    """{file name: notebook stem} for the files ``results/<pattern>``: from each run's
    ``NN.outputs`` manifest, else the notebook whose code names the file, else "other"."""
    owner = {}
    folder = Path(pattern).parent.name
    for nb in notebooks:
        manifest = nb.with_suffix(".outputs")
        if manifest.exists():
            owner.update({Path(line).name: nb.stem
                          for line in manifest.read_text(encoding="utf-8").split()
                          if Path(line).parent.name == folder})
    texts = {nb.stem: nb.read_text(encoding="utf-8") for nb in notebooks}
    for p in sorted(results.glob(pattern)):
        if p.name not in owner:
            owner[p.name] = _named_by(p.stem, texts)
    return owner


def format_page(readme: Path, stage_page: Path) -> str:
    """A page that includes ``readme`` at build time (its text is never copied)."""
    rel = os.path.relpath(readme, stage_page.parent)
    return f"```{{include}} {rel}\n```\n"


def point_readme_includes(stage_page: Path) -> None:
    """A page's includes of the top-level README are written ``../README.md`` (true in
    book/); rewrite them to point at it from where the page is staged."""
    rel = os.path.relpath(ROOT / "README.md", stage_page.parent)
    text = stage_page.read_text(encoding="utf-8")
    stage_page.write_text(text.replace("{include} ../README.md", f"{{include}} {rel}"),
                          encoding="utf-8")


def stage(results: Path, stage_dir: Path, pdf: bool = False) -> list[Path]:
    """Assemble the Sphinx source tree in ``stage_dir``; returns the notebooks staged."""
    if stage_dir.exists():
        shutil.rmtree(stage_dir)
    shutil.copytree(BOOK, stage_dir, ignore=shutil.ignore_patterns(
        "build.py", "chromium_cdp.py", "__pycache__", "figures.toml"))
    point_readme_includes(stage_dir / "benchmarks.md")
    static = stage_dir / "_static"
    _bundle_scripts(static)
    downloads = stage_dir / "_extra" / "downloads"
    for sub in ("notebooks", "tables", "figures"):
        (downloads / sub).mkdir(parents=True, exist_ok=True)
    nb_dir = stage_dir / "notebooks"
    nb_dir.mkdir(exist_ok=True)
    notebooks = sorted((results / "notebooks").glob(NOTEBOOK_GLOB))
    captions = load_captions()
    figure_files = sorted((results / "figures").glob("*"))
    for f in figure_files:
        if f.suffix in (".png", ".pdf"):
            shutil.copy2(f, downloads / "figures" / f.name)
    specs = {f.stem: gws_spec(json.loads(f.read_text(encoding="utf-8")))
             for f in figure_files if f.suffix == ".json" and f.with_suffix(".png").exists()}
    fig_owner = _owners(results, notebooks, "figures/*.png")
    table_owner = _owners(results, notebooks, "tables/*.csv")
    ledger = pd.read_csv(results / "ledger.csv", dtype=str, keep_default_na=False)
    shutil.copy2(results / "ledger.csv", downloads / "ledger.csv")
    if "source" not in ledger:
        ledger = ledger.assign(source="")
    pages, anchors = {}, []
    for nb in notebooks:
        shutil.copy2(nb, downloads / "notebooks" / nb.name)
        # a figure with no manifest entry whose name gam builds (not the notebook's code) is
        # "other": the inline images themselves decide whether it is this notebook's
        mine = {Path(n).stem: results / "figures" / n for n, o in fig_owner.items()
                if o in (nb.stem, "other") and (results / "figures" / n).exists()}
        found = prepare_notebook(nb, nb_dir / nb.name, captions, mine, specs)
        tables = sorted(n for n, o in table_owner.items()
                        if o == nb.stem and (results / "tables" / n).exists())
        for t in tables:
            shutil.copy2(results / "tables" / t, downloads / "tables" / t)
        pages[f"notebooks/{nb.stem}"] = {
            "notebook": f"../downloads/notebooks/{nb.name}",
            "tables": [{"name": t, "href": f"../downloads/tables/{t}"} for t in tables],
            "command": f"make results/notebooks/{nb.name}", "figures": found["figures"],
            "unmatched": found["unmatched"]}
        for k, r in ledger[ledger["source"] == nb.stem].iterrows():
            anchors.append((k, claim_target(r.to_dict(), found)))
    ledger["anchor"] = ""
    for k, a in anchors:
        ledger.loc[k, "anchor"] = a
    (stage_dir / "_book.json").write_text(json.dumps(
        {"stamp": build_stamp(), "pages": pages}, indent=1), encoding="utf-8")
    for name, readme in format_pages().items():
        page = stage_dir / "formats" / f"{name}.md"
        page.parent.mkdir(exist_ok=True)
        page.write_text(format_page(readme, page), encoding="utf-8")
    (stage_dir / "ledger.md").write_text(
        ledger_page(ledger, {nb.stem for nb in notebooks}), encoding="utf-8")
    (stage_dir / "_ledger_summary.md").write_text(ledger_summary(ledger), encoding="utf-8")
    (stage_dir / "_pdf_link.md").write_text(
        f'<a href="downloads/{PDF_NAME}" id="book-pdf">The whole book as one PDF</a> '
        "(printed from these pages, with a contents page and an outline).\n" if pdf else
        "A PDF of the whole book is built by `make book-pdf`.\n", encoding="utf-8")
    (stage_dir / "figures.md").write_text(figures_page(results, notebooks, captions, specs),
                                          encoding="utf-8")
    return notebooks


def _bundle_scripts(static: Path) -> None:
    """MathJax (jupyter-server-mathjax) and plotly.js (plotly) copied from the installed
    packages into the book's _static: a page fetches nothing from the network."""
    import jupyter_server_mathjax
    import plotly

    mj = Path(jupyter_server_mathjax.__file__).parent / "static"
    # HTML-CSS output and its web fonts are not used (conf.py renders SVG).
    shutil.copytree(mj, static / "mathjax", dirs_exist_ok=True,
                    ignore=lambda d, names: [n for n in names if n == "HTML-CSS"
                                             and Path(d).name in ("output", "fonts")])
    shutil.copy2(Path(plotly.__file__).parent / "package_data" / "plotly.min.js",
                 static / "plotly.min.js")


def publish(html_dir: Path, out: Path) -> None:
    """Replace the book in ``out`` by ``html_dir`` (review screenshots in it are kept)."""
    out.mkdir(parents=True, exist_ok=True)
    for old in out.iterdir():
        if old.name != "_screenshots":
            shutil.rmtree(old) if old.is_dir() else old.unlink()
    shutil.copytree(html_dir, out, dirs_exist_ok=True)


# --------------------------------------------------------------------------------------------
# The PDF: every page in reading order in one print document, printed by headless Chromium.

PDF_NAME = "gam-book.pdf"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync", "--proxy-server=127.0.0.1:9",
                  "--proxy-bypass-list=<-loopback>"]
#: Page.printToPDF's parameters: what ``--print-to-pdf --no-pdf-header-footer
#: --generate-pdf-document-outline`` asks for (the page size and the page numbers are
#: print.css's @page rules).
PDF_PARAMS = {"printBackground": True, "preferCSSPageSize": True, "displayHeaderFooter": False,
              "generateDocumentOutline": True}
#: Seconds the whole print may take (the book prints in ~10 s at load 4).
PRINT_TIMEOUT = 600
#: The first print only has to find where each page starts: everything but the pages' titles
#: (which make the outline) is laid out as in the second print but not painted, so it costs
#: a third of a full print (measured).
LAYOUT_ONLY = ("body.print-book * { visibility: hidden !important; } "
               "body.print-book h1, body.print-book h1 * { visibility: visible !important; }")


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or (
        "/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)


def reading_order(html_root: Path) -> list[Path]:
    """The book's pages as its "next" links chain them, from the front page."""
    pages, page = [], html_root / "index.html"
    while page.exists() and page not in pages:
        pages.append(page)
        m = re.search(r'<link rel="next" title="[^"]*" href="([^"]+)"',
                      page.read_text(encoding="utf-8"))
        if not m:
            break
        page = (page.parent / html.unescape(m.group(1)).split("#")[0]).resolve()
    return pages


def _key(page: Path, html_root: Path) -> str:
    return "p-" + re.sub(r"[^\w-]+", "-", str(page.relative_to(html_root).with_suffix("")))


def print_document(html_root: Path) -> tuple[str, list]:
    """(the print document, [(key, title)]): a contents page (its page numbers empty, filled in
    by :func:`print_pdf`), then each page's body with ids prefixed by the page (so links
    between pages stay links inside the PDF)."""
    from bs4 import BeautifulSoup

    pages = reading_order(html_root)
    keys = {p: _key(p, html_root) for p in pages}
    parts, toc = [], []
    for page in pages:
        soup = BeautifulSoup(page.read_text(encoding="utf-8"), "html.parser")
        body = soup.select_one("div.body")
        if body is None:
            continue
        for el in body.select("div.gws-3d, script, button.toggle-code, details.hide"):
            el.decompose()
        key = keys[page]
        for el in body.find_all(id=True):
            el["id"] = f"{key}--{el['id']}"
        for el in body.find_all(["a", "img", "link"]):
            attr = "src" if el.name == "img" else "href"
            ref = el.get(attr)
            if not ref or re.match(r"^[a-z]+:", ref):
                continue
            path, _, frag = ref.partition("#")
            target = (page.parent / path).resolve() if path else page
            if target in keys:
                el[attr] = f"#{keys[target]}--{frag}" if frag else f"#{keys[target]}"
            else:
                el[attr] = os.path.relpath(target, html_root) + (f"#{frag}" if frag else "")
        h1 = body.find("h1")
        title = " ".join(h1.get_text("").rstrip("¶# ").split()) if h1 else page.stem
        toc.append((key, title))
        parts.append(f'<section class="print-page" id="{key}">{body.decode_contents()}</section>')
    rows = "".join(f'<li><a href="#{k}">{html.escape(t)}</a><span class="toc-page"></span></li>'
                   for k, t in toc)
    stamp = json.dumps(build_stamp())
    head = ('<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            "<title>gam — Grasp Analysis Methodology, reproduced</title>"
            '<link rel="stylesheet" href="_static/alabaster.css">'
            '<link rel="stylesheet" href="_static/gam.css">'
            '<link rel="stylesheet" href="_static/print.css"></head><body class="print-book">')
    toc_html = (f'<section class="print-toc"><h1>Contents</h1><ol class="toc">{rows}</ol>'
                f'<p class="build-stamp">Build: {html.escape(stamp)}</p></section>')
    return head + toc_html + "".join(parts) + "</body></html>", toc


def read_pdf(pdf: Path | bytes) -> tuple[int, list[tuple[int, str, int]]]:
    """(page count, outline [(level, title, page number)]) of a PDF Chromium printed (a file or
    its bytes; its objects are not compressed into object streams, only page contents are)."""
    data = pdf if isinstance(pdf, bytes) else pdf.read_bytes()
    objs = {int(m.group(1)): m.group(2) for m in
            re.finditer(rb"(\d+) 0 obj\s*(.*?)\s*endobj", data, re.S)}
    pages_root = next(k for k, v in objs.items() if re.search(rb"/Type\s*/Pages\b", v)
                      and not re.search(rb"/Parent\s", v))

    def kids(k):
        v = objs[k]
        if re.search(rb"/Type\s*/Pages\b", v):
            m = re.search(rb"/Kids\s*\[([^\]]*)\]", v)
            return [p for r in re.findall(rb"(\d+) 0 R", m.group(1)) for p in kids(int(r))]
        return [k]
    order = {p: i + 1 for i, p in enumerate(kids(pages_root))}

    def title(v: bytes) -> str:
        m = re.search(rb"/Title\s*(\((?:\\.|[^\\)])*\)|<[0-9A-Fa-f]*>)", v, re.S)
        raw = m.group(1)
        if raw.startswith(b"<"):
            b = bytes.fromhex(raw[1:-1].decode())
        else:
            b = re.sub(rb"\\([0-7]{1,3}|.)", lambda e: bytes([int(e.group(1), 8)])
                       if e.group(1)[:1].isdigit() else {b"n": b"\n", b"r": b"\r", b"t": b"\t"}
                       .get(e.group(1), e.group(1)), raw[1:-1], flags=re.S)
        return b[2:].decode("utf-16-be") if b[:2] == b"\xfe\xff" else b.decode("latin-1")

    outline: list[tuple[int, str, int]] = []

    def walk(k, level):
        while k is not None:
            v = objs[k]
            dest = re.search(rb"/Dest\s*\[\s*(\d+) 0 R", v)
            outline.append((level, title(v), order.get(int(dest.group(1)), 0) if dest else 0))
            first = re.search(rb"/First\s+(\d+) 0 R", v)
            if first:
                walk(int(first.group(1)), level + 1)
            nxt = re.search(rb"/Next\s+(\d+) 0 R", v)
            k = int(nxt.group(1)) if nxt else None
    root = next((k for k, v in objs.items() if re.search(rb"/Type\s*/Outlines\b", v)), None)
    if root is not None:
        first = re.search(rb"/First\s+(\d+) 0 R", objs[root])
        if first:
            walk(int(first.group(1)), 1)
    return len(order), outline


def print_pdf(html_root: Path, out: Path) -> Path:
    """Print the book (reading order, contents with page numbers, numbered pages, an outline)
    to ``out`` with one headless Chromium on one load of the print document: printed once
    unpainted (:data:`LAYOUT_ONLY`) to learn from the outline where each page starts, then
    once more with those numbers written into the contents."""
    exe = chromium()
    if exe is None:
        raise RuntimeError("book PDF: chromium is not installed (apt-get install chromium)")
    if str(BOOK) not in sys.path:       # book/ is no package: its DevTools driver beside this file
        sys.path.insert(0, str(BOOK))
    from chromium_cdp import Chromium

    doc = html_root / "_print.html"
    text, toc = print_document(html_root)
    doc.write_text(text, encoding="utf-8")
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        with tempfile_dir() as work, Chromium(exe, CHROMIUM_FLAGS, Path(work)) as browser, \
                browser.page(doc.as_uri(), PRINT_TIMEOUT) as page:
            page.evaluate("document.fonts.ready.then(() => true)")
            page.evaluate(_style_script(LAYOUT_ONLY))
            numbers = contents_numbers(toc, page.print_pdf(**PDF_PARAMS))
            page.evaluate(_numbers_script(numbers))
            out.write_bytes(page.print_pdf(**PDF_PARAMS))
    finally:
        doc.unlink(missing_ok=True)
    return out


def contents_numbers(toc: list[tuple[str, str]], pdf: bytes) -> dict[str, int]:
    """{page key: the PDF page its title starts on}, from the outline of ``pdf`` (its first
    entry is the contents page itself)."""
    _, outline = read_pdf(pdf)
    tops = [(t, p) for lvl, t, p in outline if lvl == 1][1:]
    return {k: p for (k, _), (_, p) in zip(toc, tops, strict=False)}


def _style_script(css: str) -> str:
    """JavaScript that adds ``css`` to the page as the style element #gam-layout-only."""
    return ("(() => { const s = document.createElement('style'); s.id = 'gam-layout-only'; "
            f"s.textContent = {json.dumps(css)}; document.head.appendChild(s); return true; }})()")


def _numbers_script(numbers: dict[str, int]) -> str:
    """JavaScript that removes #gam-layout-only and writes each page's number into its row of
    the contents (the row's link names the page)."""
    return ("(() => { document.getElementById('gam-layout-only').remove(); "
            f"for (const [k, n] of Object.entries({json.dumps(numbers)})) "
            "document.querySelector(`ol.toc a[href=\"#${k}\"] + .toc-page`).textContent = n; "
            "return true; })()")


def tempfile_dir():
    import tempfile

    return tempfile.TemporaryDirectory(prefix="gam-book-chromium-")


def build(results: Path, out: Path, stage_dir: Path, linkcheck: bool = False,
          quiet: bool = True, pdf: bool = False) -> int:
    """Stage and build (and with ``pdf`` print the book to downloads/gam-book.pdf); returns
    Sphinx' exit status (0 when there was no warning)."""
    notebooks = stage(results, stage_dir, pdf=pdf)
    if not notebooks:
        print(f"book: no executed notebooks in {results / 'notebooks'}; run `make notebooks`",
              file=sys.stderr)
        return 2
    common = ["-W", "--keep-going", "-j", "1"] + (["-q"] if quiet else [])
    # Built inside the stage, then copied: myst-nb writes a jupyter_execute/ folder beside
    # the output directory, which must not land in results/.
    html_dir = stage_dir / "html"
    status = build_main(["-b", "html", "-d", str(stage_dir / ".doctrees"), *common,
                         str(stage_dir), str(html_dir)])
    if status == 0 and pdf:
        print_pdf(html_dir, html_dir / "downloads" / PDF_NAME)
    if status == 0:
        publish(html_dir, out)
    if status == 0 and linkcheck:
        status = build_main(["-b", "linkcheck", "-d", str(stage_dir / ".doctrees"), *common,
                             str(stage_dir), str(stage_dir / ".linkcheck")])
    return status


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "book")
    ap.add_argument("--stage", type=Path, default=ROOT / "build" / "book-src")
    ap.add_argument("--linkcheck", action="store_true")
    ap.add_argument("--pdf", action="store_true", help=f"also print downloads/{PDF_NAME}")
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args(argv)
    return build(a.results.resolve(), a.out.resolve(), a.stage.resolve(), a.linkcheck,
                 quiet=not a.verbose, pdf=a.pdf)


if __name__ == "__main__":
    sys.exit(main())
