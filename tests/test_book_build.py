"""book/build.py without a browser: ledger chapters, the ledger page's rows and links, the
status summary, data-format pages found and included (not copied)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pandas as pd
import pytest

pytestmark = pytest.mark.book

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def build():
    spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("section, chapter", [
    ("Table 3.2", "Chapter 3"), ("A.2 step 6", "Appendix A"), ("4.2.1", "Chapter 4"),
    ("Figure 4.5 caption", "Chapter 4"), ("3.5 (Table 3.4)", "Chapter 3"), ("intro", "other")])
def test_chapter_of(build, section, chapter):
    assert build.chapter_of(section) == chapter


def test_ledger_page_rows_links_and_escaping(build):
    ledger = pd.DataFrame({
        "id": ["a", "b<c"], "section": ["Table 3.2", "A.3"], "quantity": ["q", "x & y"],
        "unit": ["N", ""], "thesis_value": ["1", "2"], "computed_value": ["1", "3"],
        "tolerance": ["0.1", "0.1"], "status": ["reproduced", "not-reproducible"],
        "note": ["", ""], "source": ["01_nb", "99_missing"]})
    page = build.ledger_page(ledger, {"01_nb"})
    assert page.count('<tr data-chapter=') == 2
    assert 'href="notebooks/01_nb.html"' in page and "99_missing.html" not in page
    assert "b&lt;c" in page and "x &amp; y" in page
    assert 'data-chapter="Appendix A" data-status="not-reproducible"' in page
    summary = build.ledger_summary(ledger)
    assert "2 rows" in summary and 'href="ledger.html#status=reproduced">1 reproduced' in summary


def test_every_data_readme_is_a_page_that_includes_it(build, tmp_path):
    pages = build.format_pages()
    assert set(pages.values()) == set((ROOT / "data").rglob("README.md"))
    assert pages["data"] == ROOT / "data" / "README.md"
    page = tmp_path / "formats" / "grasps.md"
    text = build.format_page(ROOT / "data" / "grasps" / "README.md", page)
    assert text.startswith("```{include} ") and "Grasp configurations" not in text
