import math

import pandas as pd
import pytest

from gam import ledger


@pytest.fixture
def refs():
    return pd.DataFrame({"id": ["a"], "section": ["§1"], "quantity": ["x"], "unit": ["N"],
                         "thesis_value": [1.0]}).set_index("id")


def test_entry_status(refs):
    assert ledger.entry(refs, "a", 1.0004, 1e-3)["status"] == "reproduced"
    assert ledger.entry(refs, "a", 1.1, 1e-3, note="why")["status"] == "differs-explained"
    row = ledger.entry(refs, "a", None, 1e-3, note="not given")
    assert row["status"] == "not-reproducible" and math.isnan(row["computed_value"])


def test_entry_needs_note_when_not_reproduced(refs):
    with pytest.raises(ValueError):
        ledger.entry(refs, "a", 2.0, 1e-3)


def test_unknown_reference(refs):
    with pytest.raises(KeyError):
        ledger.entry(refs, "nope", 1.0, 1e-3)


def test_collate_roundtrip(tmp_path, refs):
    ledger.write_part([ledger.entry(refs, "a", 1.0, 1e-3)], tmp_path, "01_x")
    df = ledger.collate(tmp_path)
    assert list(df["id"]) == ["a"] and df["source"][0] == "01_x"
    assert (tmp_path / "ledger.md").read_text().startswith("# Reproduction ledger")


def test_forced_status_keeps_value_but_never_forces_reproduced(refs):
    row = ledger.entry(refs, "a", 1.0, 1e-3, note="reconstructed", status="not-reproducible")
    assert row["status"] == "not-reproducible" and row["computed_value"] == 1.0
    with pytest.raises(ValueError):
        ledger.entry(refs, "a", 2.0, 1e-3, note="x", status="reproduced")
