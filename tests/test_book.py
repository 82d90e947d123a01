"""The HTML book, checked as a reader sees it: built from this session's executed notebooks
(``regenerated``), then every page opened in headless Chromium.

Fails on a Sphinx warning or a broken local link (Sphinx' linkcheck, local links only), a
missing notebook page, a notebook page with fewer figures than its notebook has, an image the
browser could not load, a link to a page or anchor that does not exist, a link to the network,
or a ledger page whose row count differs from ``ledger.csv``. A PNG screenshot of every page
goes to ``results/book/_screenshots/`` for review. Skipped when Chromium is missing (CI
installs it through ``.ci/run``).

``GAM_BOOK_RESULTS=results pytest tests/test_book.py`` builds from an existing results
directory instead of executing the notebooks again.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists()
                                        else None)
SCREENSHOTS = ROOT / "results" / "book" / "_screenshots"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--virtual-time-budget=4000"]

# Appended to a copy of each page: after load, every image the browser failed to decode and
# every element carrying an id are written into the DOM, where --dump-dom shows them.
PROBE = """<script>
window.addEventListener("load", function () {
  document.querySelectorAll("img").forEach(function (i) {
    i.setAttribute("data-probe", i.complete && i.naturalWidth > 0 ? "ok" : "broken");
  });
  document.body.setAttribute("data-probe-done", "1");
});
</script>"""

pytestmark = [pytest.mark.book,
              pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                                 "(apt-get install chromium; .ci/run does this in CI)")]


def _builder():
    spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class _Page(HTMLParser):
    """Links, images, ids and ledger rows of one rendered DOM."""

    def __init__(self):
        super().__init__()
        self.links, self.images, self.ids = [], [], set()
        self.ledger_rows = self.visible_rows = 0
        self.done, self._in_ledger = False, False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        elif tag == "img":
            self.images.append((a.get("src", ""), a.get("data-probe")))
        elif tag == "table" and a.get("id") == "ledger":
            self._in_ledger = True
        elif tag == "tr" and self._in_ledger and "data-status" in a:
            self.ledger_rows += 1
            self.visible_rows += "display: none" not in a.get("style", "")
        elif tag == "body" and a.get("data-probe-done"):
            self.done = True
        elif tag in ("script", "link") and (a.get("src") or a.get("href", "")).startswith(
                ("http:", "https:", "//")):
            self.links.append("external-resource:" + (a.get("src") or a.get("href")))

    def handle_endtag(self, tag):
        if tag == "table":
            self._in_ledger = False


def _render(page: Path, html_root: Path, profile: Path, fragment: str = "") -> _Page:
    """The DOM of ``page`` after Chromium loaded it (through a probe copy beside it), and its
    screenshot under results/book/_screenshots/."""
    probe = page.with_name(f"_probe_{page.name}")
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"),
                     encoding="utf-8")
    parts = page.relative_to(html_root).with_suffix("").parts + ((fragment,) if fragment else ())
    png = SCREENSHOTS / ("__".join(parts).replace("=", "-") + ".png")
    try:
        out = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}",
                              "--window-size=1280,1800", f"--screenshot={png}", "--dump-dom",
                              probe.as_uri() + (f"#{fragment}" if fragment else "")],
                             capture_output=True, text=True, timeout=180)
    finally:
        probe.unlink()
    parsed = _Page()
    parsed.feed(out.stdout)
    assert parsed.done, f"{page.name}: Chromium did not render the page: {out.stderr[-500:]}"
    return parsed


@pytest.fixture(scope="module")
def book(tmp_path_factory, request):
    """(results dir, built book dir), the book built with -W and checked by linkcheck."""
    results = os.environ.get("GAM_BOOK_RESULTS")
    results = Path(results).resolve() if results else request.getfixturevalue("regenerated")
    tmp = tmp_path_factory.mktemp("book")
    status = _builder().build(results, tmp / "html", tmp / "src", linkcheck=True)
    assert status == 0, "the book build or its local link check reported a problem (see above)"
    return results, tmp / "html"


def _internal_target(page: Path, href: str) -> tuple[Path, str] | None:
    """(file, fragment) a local link points to; None for links with a scheme (http, mailto)."""
    u = urlsplit(href)
    if u.scheme or u.netloc:
        return None
    target = (page.parent / unquote(u.path)).resolve() if u.path else page
    return (target / "index.html" if target.is_dir() else target), unquote(u.fragment)


@pytest.fixture(scope="module")
def rendered(book, tmp_path_factory) -> dict[Path, _Page]:
    """{page: rendered DOM} for every page of the book, two Chromium processes at a time."""
    _, html_root = book
    pages = sorted(p for p in html_root.rglob("*.html") if "_static" not in p.parts)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    profiles = [tmp_path_factory.mktemp("chromium") for _ in range(2)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        doms = pool.map(lambda ip: _render(ip[1], html_root, profiles[ip[0] % 2]),
                        enumerate(pages))
        return dict(zip(pages, doms, strict=True))


def test_images_load(rendered, book):
    _, html_root = book
    broken = [f"{p.relative_to(html_root)}: {src[:80]}" for p, dom in rendered.items()
              for src, state in dom.images if state != "ok"]
    assert not broken, "images the browser could not load:\n" + "\n".join(broken)


def test_links_resolve_and_nothing_is_fetched(rendered, book):
    _, html_root = book
    problems = []
    for page, dom in rendered.items():
        name = page.relative_to(html_root)
        for href in dom.links:
            if href.startswith("external-resource:"):
                problems.append(f"{name}: loads {href.split(':', 1)[1]} from the network")
                continue
            t = _internal_target(page, href)
            if t is None:
                continue
            target, frag = t
            if not target.exists():
                problems.append(f"{name}: broken link {href}")
            elif (frag and "=" not in frag             # "#status=fitted" is a ledger filter
                  and target in rendered and frag not in rendered[target].ids):
                problems.append(f"{name}: link {href}: no element with id {frag!r}")
    assert not problems, "\n".join(problems)


def test_every_notebook_has_a_page_with_its_figures(rendered, book):
    results, html_root = book
    notebooks = sorted((results / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    assert notebooks, f"no executed notebooks in {results}"
    index_links = rendered[html_root / "index.html"].links
    problems = []
    for nb in notebooks:
        page = html_root / "notebooks" / f"{nb.stem}.html"
        if page not in rendered:
            problems.append(f"notebook {nb.name} has no page")
            continue
        cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        figures = sum("image/png" in o.get("data", {}) for c in cells for o in c.get("outputs", []))
        if len(rendered[page].images) < figures:
            problems.append(f"{page.name}: {len(rendered[page].images)} images, the notebook "
                            f"has {figures} figures")
        if not any(h.split("#")[0].endswith(f"notebooks/{nb.stem}.html") for h in index_links):
            problems.append(f"index.html does not link to {nb.stem}")
    assert not problems, "\n".join(problems)


def test_ledger_page_shows_every_row(rendered, book):
    results, html_root = book
    ledger = pd.read_csv(results / "ledger.csv")
    assert rendered[html_root / "ledger.html"].ledger_rows == len(ledger)


def test_ledger_filter_from_the_address(book, tmp_path):
    """ledger.html#status=S (the front page links each status count so) shows only S rows."""
    results, html_root = book
    ledger = pd.read_csv(results / "ledger.csv")
    status = ledger["status"].value_counts().index[-1]
    dom = _render(html_root / "ledger.html", html_root, tmp_path / "profile",
                  fragment=f"status={status}")
    assert dom.visible_rows == int((ledger["status"] == status).sum())
