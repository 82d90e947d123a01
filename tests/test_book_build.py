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
    assert page.count(' data-chapter=') == 2
    assert 'href="notebooks/01_nb.html"' in page and "99_missing.html" not in page
    assert 'data-notebook="01_nb"' in page and "no rows match" in page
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


def test_ledger_rows_link_to_their_anchor(build):
    ledger = pd.DataFrame({
        "id": ["a"], "section": ["Table 3.2"], "quantity": ["q"], "unit": ["N"],
        "thesis_value": ["1"], "computed_value": ["1"], "tolerance": ["0.1"],
        "status": ["reproduced"], "note": [""], "source": ["01_nb"],
        "anchor": ["table-ch3_table3_2"]})
    assert 'href="notebooks/01_nb.html#table-ch3_table3_2"' in build.ledger_page(ledger, {"01_nb"})


def _saved_figure_names() -> set[str]:
    """Every figure name a notebook or a gam report saves by a literal name."""
    import json
    import re

    texts = ["".join(c["source"]) for p in (ROOT / "notebooks").glob("*.ipynb")
             for c in json.loads(p.read_text(encoding="utf-8"))["cells"]]
    texts += [p.read_text(encoding="utf-8") for p in (ROOT / "gam").rglob("*.py")]
    names = set()
    for t in texts:
        names |= set(re.findall(r'save_figure\((?:[^"()]|\([^()]*\))*?"(\w+)"', t))
    return names


def test_every_saved_figure_has_a_caption_and_every_caption_a_figure(build):
    captions = build.load_captions()
    names = _saved_figure_names() | {f"ch3_fig3_{n}_{g}_{k}" for g, (a, b) in
                                     {"surface": (6, 7), "three_point": (8, 9),
                                      "four_point": (10, 11)}.items()
                                     for n, k in ((a, "hulls"), (b, "projections"))}
    missing = sorted(n for n in names if build.caption_for(n, captions) is None)
    assert not missing, f"figures with no entry in book/figures.toml: {missing}"
    stale = sorted(k for k in captions if "{name}" not in k and k not in names)
    assert not stale, f"book/figures.toml entries no notebook saves: {stale}"
    for key, meta in captions.items():
        assert meta.get("number") and len(meta.get("caption", "")) > 40, key
        assert "$" not in meta["caption"], f"{key}: captions are HTML text, not TeX"
    assert build.caption_for("ch3_mine_hulls", captions)["caption"].count("'mine'") == 1


def test_object_reprs_are_dropped_and_results_kept(build):
    def result(text, **more):
        return {"output_type": "execute_result", "data": {"text/plain": text, **more}}
    assert build.is_object_repr(result("[PosixPath('../results/figures/a.png')]"))
    assert build.is_object_repr(result("['surface', 'three_point']"))
    assert build.is_object_repr(result("<gam.grasp.GraspConfig object at 0x7f00>"))
    assert not build.is_object_repr(result("0.3462"))
    assert not build.is_object_repr(result("[1, 2]", **{"text/html": "<table></table>"}))


def test_a_ledger_value_is_found_where_it_is_printed(build):
    assert build._shows("eps = 0.346214 N", "0.3462143")
    assert build._shows("Q 0.3462", "0.34621")
    assert not build._shows("0.35", "0.3462")          # too few digits to tell
    assert not build._shows("0.3471", "0.3462")


@pytest.mark.parametrize("view", [("Fx", "Fz"), ("Fy", "Fz"), ("Fz", "Fx"), ("Fx", "Fy")])
def test_projection_camera_shows_the_panel_as_drawn(build, view):
    """The rotatable projection starts as the static panel: orthographic, looking along the
    third axis, the panel's first axis to the right and its second up (right = view
    direction × up, the camera's convention)."""
    import numpy as np

    axes = ["Fx", "Fy", "Fz"]
    cam = build.projection_camera(axes, view)
    eye = np.array([cam["eye"][k] for k in "xyz"])
    up = np.array([cam["up"][k] for k in "xyz"])
    e = np.eye(3)
    e0, e1 = e[axes.index(view[0])], e[axes.index(view[1])]
    assert cam["projection"]["type"] == "orthographic"
    assert abs(eye @ e0) < 1e-12 and abs(eye @ e1) < 1e-12 and np.linalg.norm(eye) > 0
    assert np.allclose(up, e1)
    assert np.allclose(np.cross(-eye / np.linalg.norm(eye), up), e0)
