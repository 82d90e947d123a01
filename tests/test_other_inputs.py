"""Every notebook on inputs that are not the thesis': the user's own grasp files (five rim
contacts, and a four-contact layout of their own; notebook 01 also the two closed-form designs
of test_ch3_notebooks), placement and pull CSVs derived from the shipped ones with renamed
grippers and changed values, a hand-timed one-chip program, a smaller design space and another μ
(tests/user_inputs.py). The executed notebooks' Markdown outputs must state this run: no thesis
number (``data/thesis_values/*.csv``, as printed) and no sentence that only describes the
thesis' inputs.

The runs are ``conftest.on_user_inputs``'s, shared with the modules that check other things
of them; small parameters keep the whole file to a few minutes on two cores.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest
from conftest import ROOT
from user_inputs import STEMS

pytestmark = pytest.mark.notebooks

DATA = ROOT / "data"

#: Sentences (or their telling parts) that describe only the thesis' own inputs.
THESIS_ONLY = (
    "five chips the script's comments name", "N = 10 per gripper", "all C(20, 10) = 184 756",
    "six tests", "four-point grasp (`candidate`)", "at N = 10", "thesis value is "
    "computed from it", "head-7", "head 7's offset is set for head 6", "1 are on the front",
    "The 1 chosen designs", "= n/a", "RMS²_four-point",
)


def _significant(text: str) -> int:
    return len(text.lstrip("-").replace(".", "").lstrip("0"))


def thesis_numbers() -> list[str]:
    """The thesis' values as printed, those specific enough to mean the thesis when they
    appear (a decimal point and at least three significant digits: '0.3462', not '0.5')."""
    vals = set()
    for p in sorted((DATA / "thesis_values").glob("*.csv")):
        for v in pd.read_csv(p, dtype=str)["thesis_value"].dropna():
            v = v.strip()
            if "." in v and _significant(v) >= 3:
                vals.add(v.lstrip("-"))
    return sorted(vals)


def leaks(markdown: str) -> list[str]:
    """The thesis numbers and thesis-only phrases found in ``markdown``."""
    nums = [v for v in thesis_numbers()
            if re.search(rf"(?<![\d.]){re.escape(v)}(?!\d)", markdown)]
    return nums + [p for p in THESIS_ONLY if p in markdown]


def test_the_leak_check_can_fail():
    assert leaks("ε = 0.3462 N and 0.1677") == ["0.1677", "0.3462"]
    assert leaks("ε = 0.34621 N, 10.180 and 1.0") == []
    assert leaks("Of 9 designs, 1 are on the front") == ["1 are on the front"]
    assert {"0.1089", "4.63", "10.18", "3.1213"} <= set(thesis_numbers())


def markdown_outputs(executed_nb: Path) -> str:
    nb = json.loads(executed_nb.read_text())
    return "\n".join("".join(o.get("data", {}).get("text/markdown", ""))
                     for c in nb["cells"] if c["cell_type"] == "code"
                     for o in c.get("outputs", []))


@pytest.mark.parametrize("stem", STEMS)
def test_notebook_states_its_own_run(stem, on_user_inputs):
    out = on_user_inputs(stem)
    md = markdown_outputs(out / "notebooks" / f"{stem}.ipynb")
    assert md.strip(), "the notebook printed no Markdown"
    assert leaks(md) == [], f"{stem} prints thesis numbers or sentences: {leaks(md)}"
    ledger = out / "ledger" / f"{stem}.csv"
    if ledger.is_file():
        rows = pd.read_csv(ledger, keep_default_na=False)
        # Appendix A.2's rows are computed from A.2's own stated contacts, not from the inputs
        rows = rows[~rows["id"].str.startswith("A2.")]
        assert set(rows["status"]) <= {"other-inputs"}, "a run on other inputs was scored"
    if stem == "05_placement":
        # the comparison table is named after this run's candidate
        assert (out / "tables" / "ch4_rim5_tests.csv").is_file()
        assert not (out / "tables" / "ch4_four_point_tests.csv").exists()
