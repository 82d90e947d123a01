"""Build the compendium's HTML book from executed notebooks, without re-executing them.

    python book/build.py [--results results] [--out results/book] [--stage build/book-src]
                         [--linkcheck]

The Sphinx source tree is assembled in ``--stage`` (never in ``book/``, so that several builds
can run at once): the pages of ``book/`` as they are, every executed notebook
``<results>/notebooks/NN_*.ipynb`` (new notebooks are picked up by the glob toctree), the
data-format pages as MyST ``include`` directives of the READMEs in ``data/`` (their text is
read at build time, never copied), and the reproduction ledger page generated from
``<results>/ledger.csv``. The build runs with ``-W --keep-going``: any Sphinx warning (a
broken cross-reference, a missing image) fails it. ``--linkcheck`` also runs Sphinx' link
checker on local links only (nothing is fetched from the network).
"""

from __future__ import annotations

import argparse
import html
import os
import re
import shutil
import sys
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


def _row(r, notebooks: set[str]) -> str:
    status = str(r["status"])
    css = STATUSES.get(status, ("info", ""))[0]
    src = str(r.get("source", ""))
    link = (f'<a href="notebooks/{html.escape(src)}.html" title="{html.escape(src)}">'
            f'{html.escape(src.split("_")[0])}</a>' if src in notebooks else _cell(src))
    cells = [_cell(r["id"]), _cell(r["section"]), _cell(r["quantity"]), _cell(r["unit"]),
             _cell(r["thesis_value"]), _cell(r["computed_value"]), _cell(r["tolerance"]),
             f'<span class="status {css}">{html.escape(status)}</span>', _cell(r["note"]), link]
    return (f'<tr data-chapter="{html.escape(chapter_of(r["section"]))}" '
            f'data-status="{html.escape(status)}">'
            + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")


def _options(values) -> str:
    return "".join(f'<option value="{html.escape(v)}">{html.escape(v)}</option>' for v in values)


def ledger_page(ledger: pd.DataFrame, notebooks: set[str]) -> str:
    """The ledger as a MyST page: a status legend, chapter/status filters (inline JS, no
    downloads) and one table row per ledger row, linked to the notebook page that wrote it."""
    if "source" not in ledger:
        ledger = ledger.assign(source="")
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
    rows = "\n".join(_row(r, notebooks) for _, r in ledger.iterrows())
    return LEDGER_TEMPLATE.format(
        n=len(ledger), legend=legend, chapters=_options(chapters), statuses=_options(statuses),
        head="".join(f"<th>{h}</th>" for h in head), rows=rows)


LEDGER_TEMPLATE = """\
# Reproduction ledger

One row per numeric claim of the thesis ({n} rows, generated from `results/ledger.csv` when the
book was built): the thesis value, the value the compendium computes, the tolerance, and a
status. The thesis' numbers come from `data/thesis_values/*.csv`; each row links to the
notebook that computed it.

```{{raw}} html
<ul class="ledger-legend">{legend}</ul>
<form class="ledger-filter" onsubmit="return false">
  <label>chapter <select id="ledger-chapter"><option value="">all</option>{chapters}</select></label>
  <label>status <select id="ledger-status"><option value="">all</option>{statuses}</select></label>
  <label>search <input id="ledger-text" type="search" placeholder="id, quantity, note"></label>
  <span id="ledger-count"></span>
</form>
<div class="ledger-wrap">
<table id="ledger" class="ledger">
<thead><tr>{head}</tr></thead>
<tbody>
{rows}
</tbody>
</table>
</div>
<script>
(function () {{
  var rows = Array.prototype.slice.call(document.querySelectorAll("#ledger tbody tr"));
  var ch = document.getElementById("ledger-chapter"), st = document.getElementById("ledger-status"),
      tx = document.getElementById("ledger-text"), out = document.getElementById("ledger-count");
  function apply() {{
    var q = tx.value.toLowerCase(), shown = 0;
    rows.forEach(function (r) {{
      var ok = (!ch.value || r.dataset.chapter === ch.value) &&
               (!st.value || r.dataset.status === st.value) &&
               (!q || r.textContent.toLowerCase().indexOf(q) >= 0);
      r.style.display = ok ? "" : "none";
      if (ok) shown += 1;
    }});
    out.textContent = shown + " of " + rows.length + " rows";
  }}
  // The filter lives in the address too (ledger.html#status=fitted&chapter=Chapter%204),
  // so a filtered view can be linked to and reloads as it was.
  function restore() {{
    var params = new URLSearchParams(location.hash.slice(1));
    ch.value = params.get("chapter") || "";
    st.value = params.get("status") || "";
    tx.value = params.get("q") || "";
    apply();
  }}
  window.addEventListener("hashchange", restore);
  function remember() {{
    var p = new URLSearchParams();
    if (ch.value) p.set("chapter", ch.value);
    if (st.value) p.set("status", st.value);
    if (tx.value) p.set("q", tx.value);
    history.replaceState(null, "", p.toString() ? "#" + p.toString() : location.pathname);
  }}
  [ch, st, tx].forEach(function (e) {{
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


def figures_page(results: Path, stage_dir: Path, notebooks: list[Path]) -> str:
    """Every saved figure (``<results>/figures/*.png``) on one page, each under the notebook
    that wrote it: from the run's ``NN.outputs`` manifest, else the notebook whose code names
    the file, else "other"."""
    owner = {}
    for nb in notebooks:
        manifest = nb.with_suffix(".outputs")
        if manifest.exists():
            owner.update({Path(line).name: nb.stem
                          for line in manifest.read_text(encoding="utf-8").split()})
    pngs = sorted((results / "figures").glob("*.png"))
    texts = {nb.stem: nb.read_text(encoding="utf-8") for nb in notebooks}
    for p in pngs:                   # no manifest (a test run): the notebook naming the file
        if p.name not in owner:
            owner[p.name] = _named_by(p.stem, texts)
    (stage_dir / "_figures").mkdir(exist_ok=True)
    lines = ["# Figures", "",
             "Every figure the notebooks saved (PNG; a PDF of each is in `results/figures/`), "
             "grouped by the notebook that made it.", ""]
    stems = [nb.stem for nb in notebooks] + ["other"]
    for stem in stems:
        mine = [p for p in pngs if owner.get(p.name, "other") == stem]
        if not mine:
            continue
        head = (f"[{stem}](notebooks/{stem}.ipynb)" if stem != "other"
                else "Other figures (no record of the notebook that saved them)")
        lines += [f"## {head}", ""]
        for p in mine:
            shutil.copy2(p, stage_dir / "_figures" / p.name)
            lines += [f"```{{figure}} _figures/{p.name}", f":alt: {p.stem}", "", f"`{p.stem}`",
                      "```", ""]
    if not pngs:
        lines.append("No figures were found in `results/figures/`.")
    return "\n".join(lines) + "\n"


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


def stage(results: Path, stage_dir: Path) -> list[Path]:
    """Assemble the Sphinx source tree in ``stage_dir``; returns the notebooks staged."""
    if stage_dir.exists():
        shutil.rmtree(stage_dir)
    shutil.copytree(BOOK, stage_dir, ignore=shutil.ignore_patterns("build.py", "__pycache__"))
    point_readme_includes(stage_dir / "benchmarks.md")
    nb_dir = stage_dir / "notebooks"
    nb_dir.mkdir(exist_ok=True)
    notebooks = sorted((results / "notebooks").glob(NOTEBOOK_GLOB))
    for nb in notebooks:
        shutil.copy2(nb, nb_dir / nb.name)
    for name, readme in format_pages().items():
        page = stage_dir / "formats" / f"{name}.md"
        page.parent.mkdir(exist_ok=True)
        page.write_text(format_page(readme, page), encoding="utf-8")
    ledger = pd.read_csv(results / "ledger.csv", dtype=str, keep_default_na=False)
    (stage_dir / "ledger.md").write_text(
        ledger_page(ledger, {nb.stem for nb in notebooks}), encoding="utf-8")
    (stage_dir / "_ledger_summary.md").write_text(ledger_summary(ledger), encoding="utf-8")
    (stage_dir / "figures.md").write_text(figures_page(results, stage_dir, notebooks),
                                          encoding="utf-8")
    return notebooks


def publish(html_dir: Path, out: Path) -> None:
    """Replace the book in ``out`` by ``html_dir`` (review screenshots in it are kept)."""
    out.mkdir(parents=True, exist_ok=True)
    for old in out.iterdir():
        if old.name != "_screenshots":
            shutil.rmtree(old) if old.is_dir() else old.unlink()
    shutil.copytree(html_dir, out, dirs_exist_ok=True)


def build(results: Path, out: Path, stage_dir: Path, linkcheck: bool = False,
          quiet: bool = True) -> int:
    """Stage and build; returns Sphinx' exit status (0 when there was no warning)."""
    notebooks = stage(results, stage_dir)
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
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args(argv)
    return build(a.results.resolve(), a.out.resolve(), a.stage.resolve(), a.linkcheck,
                 quiet=not a.verbose)


if __name__ == "__main__":
    sys.exit(main())
