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


def test_fitted_needs_a_match_and_a_note(refs):
    row = ledger.entry(refs, "a", 1.00004, 1e-4, note="tilt fitted", status="fitted")
    assert row["status"] == "fitted" and row["computed_value"] == 1.00004
    with pytest.raises(ValueError):                       # fitted but does not match
        ledger.entry(refs, "a", 1.01, 1e-4, note="tilt fitted", status="fitted")
    with pytest.raises(ValueError):                       # no note
        ledger.entry(refs, "a", 1.0, 1e-4, status="fitted")


@pytest.fixture
def pct():
    return pd.DataFrame({"id": ["p"], "section": ["T"], "quantity": ["q"], "unit": ["%"],
                         "thesis_value": [4.63]}).set_index("id")


def test_rounding_truncation(pct):
    # 4.636 truncated to 2 decimals is 4.63; rounded it is 4.64
    row = ledger.entry(pct, "p", 4.636, 1e-3, note="truncated", rounding=("truncate", 2))
    assert row["status"] == "rounding"
    row = ledger.entry(pct, "p", 4.636, 1e-3, note="rounded", rounding=("round", 2))
    assert row["status"] == "differs-explained"
    # an exact match stays reproduced even when a rounding is allowed
    assert ledger.entry(pct, "p", 4.6304, 1e-3, rounding=("truncate", 2))["status"] == "reproduced"
    with pytest.raises(ValueError):
        ledger.entry(pct, "p", 4.636, 1e-3, note="x", rounding=("floor", 2))
    with pytest.raises(ValueError):                       # rounding needs its note
        ledger.entry(pct, "p", 4.636, 1e-3, rounding=("truncate", 2))


def test_other_inputs_is_never_scored(refs):
    for computed in (1.0, 5.0, None):
        row = ledger.entry(refs, "a", computed, 1e-3, thesis_inputs=False)
        assert row["status"] == "other-inputs" and row["note"]
    row = ledger.entry(refs, "a", 1.0, 1e-3, status="fitted", note="n", thesis_inputs=False)
    assert row["status"] == "other-inputs" and row["computed_value"] == 1.0


def test_summary_counts_every_status(tmp_path):
    refs = pd.DataFrame({"id": list("abcdefgh"), "section": "§", "quantity": "x", "unit": "N",
                         "thesis_value": 1.0}).set_index("id")
    rows = [ledger.entry(refs, "a", 1.0, 1e-3),
            ledger.entry(refs, "b", 1.0, 1e-3, note="i", status="identified"),
            ledger.entry(refs, "c", 1.0, 1e-3, note="f", status="fitted"),
            ledger.entry(refs, "d", 1.009, 1e-3, note="t", rounding=("truncate", 2)),
            ledger.check(refs, "e", 1.0, 1e-3, note="arithmetic of the thesis"),
            ledger.entry(refs, "f", 2.0, 1e-3, note="d"),
            ledger.entry(refs, "g", None, 1e-3, note="n"),
            ledger.entry(refs, "h", 3.0, 1e-3, thesis_inputs=False)]
    assert [r["status"] for r in rows] == list(ledger.STATUSES)
    ledger.write_part(rows, tmp_path, "x")
    df = ledger.collate(tmp_path)
    assert ledger.status_counts(df) == {s: 1 for s in ledger.STATUSES}
    md = (tmp_path / "ledger.md").read_text()
    assert ("Summary: 8 claims: 1 reproduced, 1 identified, 1 fitted, 1 rounding, 1 check, "
            "1 differs-explained, 1 not-reproducible, 1 other-inputs; 8 rows:") in md
    for status in ledger.STATUSES:                        # every status is explained on the page
        assert f"*{status}*" in md
    ledger.write_part(rows[:1], tmp_path, "x")            # ids are unique across parts
    ledger.write_part(rows[3:4], tmp_path, "y")
    two = ledger.collate(tmp_path)
    assert ledger.summary(two).startswith("2 claims: ") and len(two) == 2


def _write_refs(tmp_path, name, text):
    d = tmp_path / "thesis_values"
    d.mkdir(exist_ok=True)
    (d / name).write_text(text)
    return d / name


def test_references_keep_text_as_written(tmp_path):
    # reference: the CSV written here; a section such as 4.1 stays text, an empty unit stays ''
    _write_refs(tmp_path, "ch4.csv", "id,section,quantity,unit,thesis_value\n"
                "lever,4.1,pull lever,,2.5\nNA,3.2,n,N,1\n")
    refs = ledger.load_references(tmp_path)
    assert list(refs.index) == ["lever", "NA"]
    assert refs.loc["lever", "section"] == "4.1" and refs.loc["lever", "unit"] == ""
    assert refs.loc["lever", "thesis_value"] == 2.5 and refs.loc["lever", "file"] == "ch4.csv"


def test_reference_errors_name_file_row_and_field(tmp_path):
    """Rows are counted with the header as row 1 (gam.errors.InputError)."""
    p = _write_refs(tmp_path, "a.csv", "id,section,quantity,unit\nx,1,q,N\n")
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path)
    assert (e.value.file, e.value.line, e.value.field) == (str(p), 1, "thesis_value")
    p.write_text("id,section,quantity,unit,thesis_value\nx,1,q,N,1.0\ny,1,q,N,one\n")
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path)
    assert (e.value.file, e.value.line, e.value.field) == (str(p), 3, "thesis_value")
    assert "'one'" in e.value.message
    p.write_text("id,section,quantity,unit,thesis_value\nx,1,q,N,1.0\n")
    _write_refs(tmp_path, "b.csv", "id,section,quantity,unit,thesis_value\nx,2,q,N,2.0\n")
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path)
    assert (e.value.file, e.value.field) == (str(tmp_path / "thesis_values"), "id")
    assert "'x'" in e.value.message
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path / "elsewhere")
    assert e.value.file == str(tmp_path / "elsewhere" / "thesis_values")


def test_tolerance_bounds_are_inclusive(refs):
    """|computed − thesis| = tolerance is within it (module docstring: ≤); 1.25 − 1.0 = 0.25
    and 1.55 truncated to one decimal = 1.5 (1.5 − 1.0 = 0.5) are exact in binary."""
    assert ledger.entry(refs, "a", 1.25, 0.25)["status"] == "reproduced"
    row = ledger.entry(refs, "a", 1.55, 0.5, note="the thesis truncates",
                       rounding=("truncate", 1))
    assert row["status"] == "rounding" and row["thesis_value"] == 1.0



def test_check_is_a_match_only_within_tolerance(refs):
    assert ledger.check(refs, "a", 1.0004, 1e-3, note="0.11 x 2.5")["status"] == "check"
    assert ledger.check(refs, "a", 1.2, 1e-3, note="x")["status"] == "differs-explained"
    assert ledger.check(refs, "a", 1.009, 1e-3, note="x",
                        rounding=("truncate", 2))["status"] == "rounding"
    assert ledger.check(refs, "a", 1.0, 1e-3, note="x", thesis_inputs=False)["status"] == \
        "other-inputs"
    with pytest.raises(ValueError):                       # a check needs its note
        ledger.check(refs, "a", 1.0, 1e-3, note="")
    with pytest.raises(ValueError):
        ledger.entry(refs, "a", 1.2, 1e-3, note="x", status="identified")


def test_matrix_cells_count_as_one_claim(tmp_path):
    ids = [f"M.r{i}c{j}" for i in (1, 2) for j in (1, 2, 3)] + ["M.total", "N.r1c1"]
    refs = pd.DataFrame({"id": ids, "section": "§", "quantity": "x", "unit": "N",
                         "thesis_value": 1.0}).set_index("id")
    rows = [ledger.entry(refs, i, 1.0, 1e-3) for i in ids[:-1]]
    rows.append(ledger.entry(refs, "N.r1c1", 2.0, 1e-3, note="d"))
    rows[2] = ledger.entry(refs, "M.r1c3", 1.009, 1e-3, note="t", rounding=("truncate", 2))
    ledger.write_part(rows, tmp_path, "x")
    df = ledger.collate(tmp_path)
    per = ledger.claims(df).set_index("claim")
    assert list(per.index) == ["M", "M.total", "N"]       # M.total is not a cell of M
    assert per.loc["M", "rows"] == 6 and per.loc["M", "status"] == "rounding"   # weakest cell
    assert per.loc["N", "status"] == "differs-explained"
    assert list(df["claim"]) == [ledger.claim_of(i) for i in df["id"]]
    line = ledger.summary(df)
    assert line.startswith("3 claims: 1 reproduced, 1 rounding, 1 differs-explained")
    assert "matrix M: 6 cells in 1 claim" in line and line.endswith(
        "8 rows: 6 reproduced, 1 rounding, 1 differs-explained")
