"""The HTML book, checked as a reader sees it: built from this session's executed notebooks
(``regenerated``), then every page opened in headless Chromium (two long-lived browsers,
one per render thread, driven over the DevTools protocol: book/chromium_cdp.py).

Fails on a Sphinx warning or a broken local link (Sphinx' linkcheck, local links only), a
missing notebook page, a notebook page with fewer figures than its notebook has, an image the
browser could not load, a link to a page or anchor that does not exist, a link to the network,
or a ledger page whose row count differs from ``ledger.csv``; and, as a reader sees the pages
(Chromium has no network: a proxy that refuses everything): a figure without its number and
caption (or whose alt text is not the caption), raw ``$…$`` maths, a truncated table, a Python
object repr, a finding or ledger row not linked to an anchor, a rotatable wrench space plotly
did not draw, a notebook page without its downloads, command and build stamp, a search for a
number that finds nothing, and a PDF whose page count or outline does not match the book's
pages. A PNG screenshot of every page, and of each rotatable figure, goes to
``results/book/_screenshots/`` for review. Skipped when Chromium is missing (CI
installs it through ``.ci/run``).

``GAM_BOOK_RESULTS=results pytest tests/test_book.py`` builds from an existing results
directory instead of executing the notebooks again.
"""

from __future__ import annotations

import importlib.util
import json
import os
import queue
import re
import sys
import threading
import zlib
import time
from concurrent.futures import ThreadPoolExecutor
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pandas as pd
import pytest
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book"))      # the DevTools driver the book build prints with
from chromium_cdp import BrowserError, Chromium  # noqa: E402
SCREENSHOTS = ROOT / "results" / "book" / "_screenshots"


def _builder():
    spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


#: book/build.py, which the book is built and its PDF printed with.
BUILD = _builder()
CHROMIUM = BUILD.chromium()
#: The build's flags (headless, no network: every request that is not a local file goes to a
#: closed port), and for screenshots no scroll bars and software WebGL.
FLAGS = [*BUILD.CHROMIUM_FLAGS, "--disable-quic", "--hide-scrollbars",
         "--enable-unsafe-swiftshader"]
#: The window (and viewport) every page is rendered and screenshotted in.
WINDOW = (1280, 1800)
#: Virtual milliseconds a page runs after its load event (what --virtual-time-budget gave).
BUDGET_MS = 8000
#: Real seconds a page may take (notebook 02 takes ~20 s at load 5); past it the page fails.
PAGE_TIMEOUT = 180
#: Render threads, each with one long-lived Chromium: the machine has two cores.
RENDER_THREADS = 2

# Appended to a copy of each page: after load, every image the browser failed to decode and
# every element carrying an id are written into the DOM, where the DOM dump shows them.
PROBE = """<script>
function gamProbe() {
  document.querySelectorAll("img").forEach(function (i) {
    i.setAttribute("data-probe", i.complete && i.naturalWidth > 0 ? "ok" : "broken");
  });
  var main = document.querySelector("div.body") || document.body, text = main.innerText, r = {};
  r.raw_math = (text.match(/\\$[^$\\s][^$\\n]{0,80}?\\$/g) || []).slice(0, 5);
  r.reprs = (text.match(
    /PosixPath\\(|WindowsPath\\(| object at 0x[0-9a-f]+|<Figure size|<IPython\\.|<matplotlib\\./g) || []);
  r.truncated = [];
  main.querySelectorAll("table").forEach(function (t) {
    var after = t.nextElementSibling ? t.nextElementSibling.innerText : "";
    if (/\\d+ rows × \\d+ columns/.test(after)) r.truncated.push("rows × columns note");
    t.querySelectorAll("td, th").forEach(function (c) {
      var x = c.innerText.trim();
      if (x === "..." || x === "…" || /\\.\\.\\.$/.test(x)) r.truncated.push(x.slice(-60));
    });
  });
  r.figures = [];
  main.querySelectorAll("img").forEach(function (i) {
    var f = i.closest("figure"), cap = f && f.querySelector("figcaption");
    var label = cap && cap.querySelector(".fig-label");
    r.figures.push({src: i.getAttribute("src").slice(-60), id: f ? f.id : "",
      label: label ? label.innerText : "", caption: cap ? cap.innerText : "",
      alt: i.getAttribute("alt") || "", pdf: !!(i.closest("a") &&
        /\\.pdf$/.test(i.closest("a").getAttribute("href")))});
  });
  r.gws = [];
  main.querySelectorAll("div.gws-3d").forEach(function (d) {
    r.gws.push({id: d.id, rendered: d.getAttribute("data-rendered") === "1",
                gl: d.querySelectorAll("canvas").length, svg: d.querySelectorAll("svg").length});
  });
  r.search_results = document.querySelectorAll("#search-results li").length;
  var out = document.createElement("script");
  out.type = "application/json"; out.id = "probe-report";
  out.textContent = JSON.stringify(r);
  document.body.appendChild(out);
  document.body.setAttribute("data-probe-done", "1");
}
window.addEventListener("load", function () {
  // after MathJax typesets and plotly draws (virtual time runs the timer at once)
  setTimeout(function () {
    if (window.MathJax && MathJax.Hub) MathJax.Hub.Queue(gamProbe); else gamProbe();
  }, 3000);
});
</script>"""

pytestmark = [pytest.mark.book,
              pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                                 "(apt-get install chromium; .ci/run does this in CI)")]


class _Page(HTMLParser):
    """Links, images, ids and ledger rows of one rendered DOM."""

    def __init__(self):
        super().__init__()
        self.links, self.images, self.ids = [], [], set()
        self.ledger_rows = self.visible_rows = 0
        self.done, self._in_ledger = False, False
        self.report: dict = {}
        self.ledger_links: list[str] = []
        self._in_report = False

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
        elif tag == "script" and a.get("id") == "probe-report":
            self._in_report = True
        elif tag == "tr" and self._in_ledger and "data-status" in a:
            self.ledger_rows += 1
            self.visible_rows += "display: none" not in a.get("style", "")
        elif tag == "body" and a.get("data-probe-done"):
            self.done = True
        elif tag in ("script", "link") and (a.get("src") or a.get("href", "")).startswith(
                ("http:", "https:", "//")):
            self.links.append("external-resource:" + (a.get("src") or a.get("href")))

        if tag == "a" and self._in_ledger and a.get("href", "").startswith("notebooks/"):
            self.ledger_links.append(a["href"])

    def handle_data(self, data):
        if self._in_report:
            self.report = json.loads(data)

    def handle_endtag(self, tag):
        if tag == "table":
            self._in_ledger = False
        elif tag == "script":
            self._in_report = False


def _render(page: Path, html_root: Path, browser: Chromium, fragment: str = "",
            query: str = "") -> _Page:
    """The DOM of ``page`` after ``browser`` loaded it (through a probe copy beside it), and its
    screenshot under results/book/_screenshots/."""
    probe = page.with_name(f"_probe_{page.name}")
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"),
                     encoding="utf-8")
    parts = page.relative_to(html_root).with_suffix("").parts + ((fragment,) if fragment else ())
    png = SCREENSHOTS / ("__".join(parts).replace("=", "-") + ".png")
    url = probe.as_uri() + (f"?{query}" if query else "") + (f"#{fragment}" if fragment else "")
    try:
        dom, shot = browser.render(url, BUDGET_MS, PAGE_TIMEOUT)
    except BrowserError as e:
        raise AssertionError(f"{page.name}: Chromium did not render the page: {e}") from e
    finally:
        probe.unlink()
    png.write_bytes(shot)
    parsed = _Page()
    parsed.feed(dom)
    assert parsed.done, (f"{page.name}: Chromium did not render the page: "
                         f"{browser.stderr_tail()[-500:]}")
    return parsed


def _heaviest_first(pages: list[Path]) -> list[int]:
    """Indices of ``pages``, those with the most rotatable (WebGL) views first, then the
    longest: notebook 02's six views take ~20 s, the plain pages under a second each, so the
    other thread renders those meanwhile instead of both waiting for notebook 02 at the end."""
    def weight(i):
        text = pages[i].read_text(encoding="utf-8")
        return text.count("gws-3d"), len(text)
    return sorted(range(len(pages)), key=weight, reverse=True)


def _render_all(pages: list[Path], html_root: Path, browsers: list[Chromium]) -> list[_Page]:
    """The rendered DOMs of ``pages`` (in that order): one thread per browser, each taking the
    next page from a shared queue; after a failure no thread starts another page."""
    jobs: queue.SimpleQueue[int] = queue.SimpleQueue()
    for i in _heaviest_first(pages):
        jobs.put(i)
    doms: list[_Page | None] = [None] * len(pages)
    failed = threading.Event()

    def work(browser):
        while not failed.is_set():
            try:
                i = jobs.get_nowait()
            except queue.Empty:
                return
            try:
                doms[i] = _render(pages[i], html_root, browser)
            except BaseException:
                failed.set()
                raise

    with ThreadPoolExecutor(max_workers=len(browsers)) as pool:
        for f in [pool.submit(work, b) for b in browsers]:
            f.result()
    return doms  # type: ignore[return-value]


@pytest.fixture(scope="module")
def browsers(tmp_path_factory):
    """One long-lived Chromium per render thread (each in a fresh profile), shared by the
    module's tests and closed after the last of them, also when one failed."""
    work = tmp_path_factory.mktemp("chromium")
    pool = [Chromium(CHROMIUM, FLAGS, work / f"browser{k}", WINDOW) for k in range(RENDER_THREADS)]
    try:
        yield pool
    finally:
        for browser in pool:
            browser.close()


@pytest.fixture(scope="module")
def book(tmp_path_factory, request):
    """(results dir, built book dir), the book built with -W and checked by linkcheck."""
    results = os.environ.get("GAM_BOOK_RESULTS")
    results = Path(results).resolve() if results else request.getfixturevalue("regenerated")
    tmp = tmp_path_factory.mktemp("book")
    status = BUILD.build(results, tmp / "html", tmp / "src", linkcheck=True, pdf=True)
    assert status == 0, "the book build or its local link check reported a problem (see above)"
    return results, tmp / "html"


def _live_processes(pgid: int) -> list[int]:
    """The pids of process group ``pgid`` that are not zombies (which PID 1 reaps)."""
    live = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue                                    # ended meanwhile
        if int(fields[2]) == pgid and fields[0] != "Z":
            live.append(int(stat.parent.name))
    return live


def test_a_page_that_fails_to_render_fails_in_time(tmp_path, monkeypatch):
    """A page that never loads fails after the page timeout with Chromium's stderr in the
    message and its browser killed, a page without the probe fails too, and the next page is
    rendered by a fresh browser: what keeps a broken page from hanging or passing the tests."""
    monkeypatch.setattr(sys.modules[__name__], "SCREENSHOTS", tmp_path)
    monkeypatch.setattr(sys.modules[__name__], "PAGE_TIMEOUT", 3)
    pages = {"hang": "<script>while (true) {}</script>", "no_probe": "<p>no closing body tag",
             "plain": "<p id='x'>a plain page</p>"}
    for name, body in pages.items():
        (tmp_path / f"{name}.html").write_text(f"<html><body>{body}" +
                                               ("</body></html>" if name != "no_probe" else ""))
    with Chromium(CHROMIUM, FLAGS, tmp_path / "browser", WINDOW) as browser:
        start = time.monotonic()
        with pytest.raises(AssertionError, match="hang.html: Chromium did not render the page: "
                           "no Page.lifecycleEvent event .* Chromium's stderr ends"):
            _render(tmp_path / "hang.html", tmp_path, browser)
        assert time.monotonic() - start < 3 + 15, "the page timeout did not end the page"
        assert browser.proc is None
        with pytest.raises(AssertionError, match="no_probe.html: Chromium did not render"):
            _render(tmp_path / "no_probe.html", tmp_path, browser)
        pgid = browser.proc.pid
        assert "x" in _render(tmp_path / "plain.html", tmp_path, browser).ids
        assert browser.starts == 2 and (tmp_path / "plain.png").stat().st_size > 0
    # SIGKILL is delivered, not awaited: a process of the group may still be exiting
    deadline = time.monotonic() + 5
    while _live_processes(pgid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _live_processes(pgid), "Chromium processes outlived close() by 5 s"


def _internal_target(page: Path, href: str) -> tuple[Path, str] | None:
    """(file, fragment) a local link points to; None for links with a scheme (http, mailto)."""
    u = urlsplit(href)
    if u.scheme or u.netloc:
        return None
    target = (page.parent / unquote(u.path)).resolve() if u.path else page
    return (target / "index.html" if target.is_dir() else target), unquote(u.fragment)


@pytest.fixture(scope="module")
def rendered(book, browsers) -> dict[Path, _Page]:
    """{page: rendered DOM} for every page of the book, on the two browsers."""
    _, html_root = book
    pages = sorted(p for p in html_root.rglob("*.html") if "_static" not in p.parts)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    return dict(zip(pages, _render_all(pages, html_root, browsers), strict=True))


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


def test_ledger_filter_from_the_address(book, browsers):
    """ledger.html#status=S (the front page links each status count so) shows only S rows."""
    results, html_root = book
    ledger = pd.read_csv(results / "ledger.csv")
    status = ledger["status"].value_counts().index[-1]
    dom = _render(html_root / "ledger.html", html_root, browsers[0],
                  fragment=f"status={status}")
    assert dom.visible_rows == int((ledger["status"] == status).sum())


def _reader_problems(rendered, html_root, key, describe) -> list[str]:
    return [f"{p.relative_to(html_root)}: {describe(x)}" for p, dom in rendered.items()
            for x in dom.report.get(key, [])]


def test_pages_read_as_a_reader_sees_them(rendered, book):
    """No raw TeX, no object repr, no table cut short, on any page."""
    _, html_root = book
    problems = (_reader_problems(rendered, html_root, "raw_math", lambda x: f"raw maths {x!r}")
                + _reader_problems(rendered, html_root, "reprs", lambda x: f"object repr {x!r}")
                + _reader_problems(rendered, html_root, "truncated",
                                   lambda x: f"truncated table cell {x!r}"))
    assert not problems, "\n".join(problems)


def test_every_figure_is_numbered_captioned_and_links_its_pdf(rendered, book):
    _, html_root = book
    problems = []
    for page, dom in rendered.items():
        if page.parent.name != "notebooks" and page.name != "figures.html":
            continue
        for f in dom.report.get("figures", []):
            where = f"{page.relative_to(html_root)}: image …{f['src']}"
            if not f["label"].startswith("Figure ") or "?" in f["label"]:
                problems.append(f"{where}: no figure number ({f['label']!r})")
            elif len(f["caption"]) < len(f["label"]) + 20:
                problems.append(f"{where}: no caption")
            elif f["alt"].split(" — ")[0] != f["label"] or f["alt"][:40] not in f["caption"]:
                problems.append(f"{where}: alt text {f['alt'][:50]!r} is not the caption")
            if not f["pdf"]:
                problems.append(f"{where}: does not link its PDF")
    assert not problems, "\n".join(problems)


def test_rotatable_wrench_spaces_render_offline(rendered, book, browsers):
    """Each plotly view was drawn (WebGL canvas) with the network off on its page; one view of
    each kind (the hulls, the projections: one builder, book/build.py's figure_html and
    gws_spec, makes every view of a kind) is drawn alone too, from the page's head scripts and
    its own figure markup only, and screenshotted (a page of its own) for review."""
    _, html_root = book
    views = [(p, g) for p, dom in rendered.items() for g in dom.report.get("gws", [])]
    page = html_root / "notebooks" / "02_grasp_wrench_space.html"
    assert len([g for p, g in views if p == page]) >= 3, "notebook 02 shows no rotatable hulls"
    problems = [f"{p.relative_to(html_root)}: {g['id']} not drawn" for p, g in views
                if not (g["rendered"] and g["gl"])]
    assert not problems, "\n".join(problems)
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(page.read_text(encoding="utf-8"), "html.parser")
    head = "".join(str(t) for t in soup.select("head link[rel=stylesheet], head script"))
    # the first view of each kind: every view costs seconds of software WebGL
    kinds = {div["id"].rsplit("_", 1)[-1]: div for div in reversed(soup.select("div.gws-3d"))}
    assert set(kinds) == {"hulls", "projections"}, sorted(kinds)
    divs = list(kinds.values())
    singles = [page.with_name(f"{div['id']}.html") for div in divs]
    for single, div in zip(singles, divs, strict=True):
        single.write_text(f"<html><head>{head}</head><body><div class='body'>"
                          f"{div.find_parent('figure')}</div></body></html>", encoding="utf-8")
    try:
        doms = _render_all(singles, html_root, browsers)
    finally:
        for single in singles:
            single.unlink()
    for single, dom in zip(singles, doms, strict=True):
        assert dom.report["gws"][0]["rendered"], f"{single.stem}: not drawn on its own"


def test_findings_and_ledger_rows_link_to_a_cell(rendered, book):
    """Every front-page finding and every ledger row links to an anchor on a notebook page
    (that the anchor exists is test_links_resolve_and_nothing_is_fetched's)."""
    results, html_root = book
    ledger = pd.read_csv(results / "ledger.csv")
    links = rendered[html_root / "ledger.html"].ledger_links
    assert len(links) == len(ledger), "a ledger row does not link to its notebook"
    bare = [h for h in links if "#" not in h or not h.split("#", 1)[1]]
    assert not bare, f"ledger rows linked to the top of a page only: {bare[:5]}"
    from bs4 import BeautifulSoup

    soup = BeautifulSoup((html_root / "index.html").read_text(encoding="utf-8"), "html.parser")
    found = soup.find(id="what-the-compendium-found")
    items = found.find("ul").find_all("li", recursive=False)
    assert items, "no findings on the front page"
    for li in items:
        assert any("#" in a["href"] and a["href"].startswith("notebooks/")
                   for a in li.find_all("a", href=True)), \
            f"finding without a link to its cell: {li.get_text()[:80]!r}"
    front = {a["href"] for a in soup.find_all("a", href=True)}
    assert "downloads/ledger.csv" in front and "downloads/gam-book.pdf" in front
    assert "@software{" in soup.get_text() and "@mastersthesis{" in soup.get_text()


def test_notebook_pages_have_downloads_command_and_stamp(book):
    results, html_root = book
    from bs4 import BeautifulSoup

    for nb in sorted((results / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        page = html_root / "notebooks" / f"{nb.stem}.html"
        soup = BeautifulSoup(page.read_text(encoding="utf-8"), "html.parser")
        meta, stamp = soup.find(id="page-meta"), soup.find(id="build-stamp")
        assert meta is not None and stamp is not None, f"{page.name}: no downloads or stamp"
        hrefs = [a["href"] for a in meta.find_all("a", href=True)]
        assert f"../downloads/notebooks/{nb.name}" in hrefs
        assert all((page.parent / h).resolve().exists() for h in hrefs), page.name
        assert f"make results/notebooks/{nb.name}" in meta.get_text()
        assert "environment.txt sha256" in stamp.get_text()
        assert soup.select("details.hide"), f"{page.name}: code cells are not collapsed"


def test_search_finds_a_number(book, browsers):
    _, html_root = book
    dom = _render(html_root / "search.html", html_root, browsers[0], query="q=0.3462")
    assert dom.report["search_results"] > 0, "searching 0.3462 finds no page"


def _stream(obj: bytes) -> bytes:
    """The data of a PDF stream object, inflated if it is Flate-encoded."""
    head, _, rest = obj.partition(b"stream")
    raw = rest.lstrip(b"\r\n")
    return zlib.decompressobj().decompress(raw) if b"/FlateDecode" in head else raw


def _to_unicode(cmap: bytes) -> dict[int, str]:
    """Glyph id -> text of a ToUnicode CMap (its bfchar and bfrange entries)."""
    glyphs = {}
    for block in re.findall(rb"beginbfchar(.*?)endbfchar", cmap, re.S):
        for g, u in re.findall(rb"<([0-9A-Fa-f]+)>\s*<([0-9A-Fa-f]+)>", block):
            glyphs[int(g, 16)] = bytes.fromhex(u.decode()).decode("utf-16-be")
    for block in re.findall(rb"beginbfrange(.*?)endbfrange", cmap, re.S):
        for lo, hi, u in re.findall(rb"<([0-9A-Fa-f]+)>\s*<([0-9A-Fa-f]+)>\s*<([0-9A-Fa-f]+)>",
                                    block):
            for i, g in enumerate(range(int(lo, 16), int(hi, 16) + 1)):
                glyphs[g] = chr(int(u, 16) + i)
    return glyphs


def pdf_text_runs(pdf: bytes, page: int) -> list[str]:
    """The text of each BT ... ET block of page ``page`` (1-based) of a PDF Chromium printed
    (Identity-H fonts with ToUnicode maps), in the order they are drawn: read here from the
    page's content stream, independently of the outline book/build.py reads."""
    objs = {int(m.group(1)): m.group(2)
            for m in re.finditer(rb"(\d+) 0 obj\s*(.*?)\s*endobj", pdf, re.S)}

    def kids(k):
        v = objs[k]
        if not re.search(rb"/Type\s*/Pages\b", v):
            return [k]
        refs = re.findall(rb"(\d+) 0 R", re.search(rb"/Kids\s*\[([^\]]*)\]", v).group(1))
        return [p for r in refs for p in kids(int(r))]
    root = next(k for k, v in objs.items()
                if re.search(rb"/Type\s*/Pages\b", v) and not re.search(rb"/Parent\s", v))
    obj = objs[kids(root)[page - 1]]
    font_refs = re.findall(rb"/(F\d+)\s+(\d+) 0 R", re.search(rb"/Font\s*<<(.*?)>>", obj, re.S)[1])
    fonts = {n.decode(): _to_unicode(_stream(objs[int(re.search(
        rb"/ToUnicode\s+(\d+) 0 R", objs[int(r)])[1])])) for n, r in font_refs}
    contents = re.search(rb"/Contents\s*(\[[^\]]*\]|\d+ 0 R)", obj)[1]
    data = b"".join(_stream(objs[int(r)]) for r in re.findall(rb"(\d+) 0 R", contents))
    runs = []
    for block in re.findall(rb"\bBT\b(.*?)\bET\b", data, re.S):
        glyphs = fonts[re.search(rb"/(F\d+)\s+[\d.]+\s+Tf", block)[1].decode()]
        hexes = b"".join(re.findall(rb"<([0-9A-Fa-f]*)>\s*Tj", block))
        runs.append("".join(glyphs.get(int(hexes[i:i + 4], 16), "\ufffd")
                            for i in range(0, len(hexes), 4)))
    return runs


def contents_rows(runs: list[str], titles: list[str]) -> dict[str, str | None]:
    """{title: the run drawn right after it} for each title found in ``runs`` (a title may be
    drawn as several runs when it wraps; white space is ignored in the match)."""
    rows, i = {}, 0
    for title in titles:
        want = "".join(title.split())
        for start in range(i, len(runs)):
            j, text = start, ""
            while j < len(runs) and len(text) < len(want):
                text += "".join(runs[j].split())
                j += 1
            if text == want:
                rows[title], i = (runs[j] if j < len(runs) else None), j + 1
                break
    return rows


def test_pdf_has_every_page_in_order_with_an_outline(book):
    _, html_root = book
    build = BUILD
    pdf = html_root / "downloads" / build.PDF_NAME
    assert pdf.exists(), "the book PDF was not built"
    pages, outline = build.read_pdf(pdf)
    order = build.reading_order(html_root)
    from bs4 import BeautifulSoup

    titles = []
    for p in order:
        h1 = BeautifulSoup(p.read_text(encoding="utf-8"), "html.parser").select_one("div.body h1")
        titles.append(" ".join(h1.get_text("", strip=False).rstrip("¶# ").split()))
    tops = [(t, n) for level, t, n in outline if level == 1]
    assert [t for t, _ in tops] == ["Contents", *titles], "the PDF outline is not the book's pages"
    starts = [n for _, n in tops]
    assert starts == sorted(starts) and len(set(starts)) == len(starts), starts
    assert pages >= len(order) + 1 and pages >= starts[-1]
    # the contents page prints, after each page's title, the page the outline starts it on
    runs = pdf_text_runs(pdf.read_bytes(), 1)
    assert runs[runs.index("Contents") - 3:runs.index("Contents")] == ["1", " of ", str(pages)]
    assert contents_rows(runs, titles) == {t: str(n) for t, n in tops[1:]}, \
        "the contents' page numbers are not where the outline starts the pages"
