import errno
import math
import os
import tempfile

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


# ----------------------------------------------------------------------------- ledger.md format
# The expected cells and lines below are written by hand from the documented format
# (markdown_cell's docstring: numbers to 6 significant digits, NaN as "—", text on one line,
# HTML and Markdown syntax escaped; to_markdown: preamble, summary, one table row per claim).

def test_markdown_cell_numbers_by_hand():
    assert ledger.markdown_cell(1.23456789) == "1.23457"          # 6 significant digits
    assert ledger.markdown_cell(2.0) == "2" and ledger.markdown_cell(-0.5) == "-0.5"
    assert ledger.markdown_cell(1234567.0) == "1.23457e+06"
    assert ledger.markdown_cell(1e-7) == "1e-07"
    assert ledger.markdown_cell(math.nan) == "—"
    assert ledger.markdown_cell(7) == "7"                          # not a float: as written


def test_markdown_cell_text_on_one_line_and_escaped():
    assert ledger.markdown_cell("a\n  b\tc ") == "a b c"
    for c in "\\`*_[]{}#|!~":                                      # each Markdown character
        assert ledger.markdown_cell(f"x{c}y") == f"x\\{c}y"
    assert ledger.markdown_cell("a < b & c > d") == "a &lt; b &amp; c &gt; d"
    assert ledger.markdown_cell("it's \"q\"") == "it's \"q\""          # quotes stay as typed
    assert ledger.markdown_cell("plain text 1.5") == "plain text 1.5"


def _ledger_frame(rows):
    df = pd.DataFrame(rows, columns=ledger.LEDGER_COLUMNS[:-1])
    df["source"] = "nb"
    return df


def test_to_markdown_layout_by_hand():
    df = _ledger_frame([
        {"id": "T.1", "section": "§4.1", "quantity": "peak *force*", "unit": "N",
         "thesis_value": 0.11, "computed_value": 0.1123456, "tolerance": 0.01,
         "status": "reproduced", "note": ""},
        {"id": "T.2", "section": "§4.2", "quantity": "rms", "unit": "mm",
         "thesis_value": 2.0, "computed_value": math.nan, "tolerance": 0.0,
         "status": "not-reproducible", "note": "data\nnot | published"}])
    lines = ledger.to_markdown(df).split("\n")
    assert lines[:2] == ["# Reproduction ledger", ""]
    assert lines[2].startswith("One row per numeric claim of the thesis: ")
    assert lines[2].endswith("Regenerated by `make all`; do not edit.")
    assert lines[3] == "" and lines[5] == "" and lines[7] == ""
    assert lines[4] == ("Summary: 2 claims: 1 reproduced, 1 not-reproducible; "
                        "2 rows: 1 reproduced, 1 not-reproducible")
    assert lines[6].startswith("Statuses: *reproduced* ")
    assert lines[6].endswith("A printed matrix is one claim of many rows (ids "
                             "`<claim>.r<i>c<j>`).")
    assert lines[8:] == [
        "| id | section | quantity | unit | thesis | computed | tolerance | status | note |",
        "|---|---|---|---|---|---|---|---|---|",
        "| T.1 | §4.1 | peak \\*force\\* | N | 0.11 | 0.112346 | 0.01 | reproduced |  |",
        "| T.2 | §4.2 | rms | mm | 2 | — | 0 | not-reproducible | data not \\| published |",
        ""]                                                         # the page ends in "\n"


def test_to_markdown_explains_the_statuses_in_order():
    """Every status is explained once, in the order of STATUSES (the module docstring's)."""
    text = ledger.to_markdown(_ledger_frame([]))
    at = [text.index(f"*{s}*") for s in ledger.STATUSES]
    assert at == sorted(at) and all(text.count(f"*{s}*") == 1 for s in ledger.STATUSES)
    assert "Summary: 0 claims: none; 0 rows: none" in text


def test_summary_without_matrices_and_of_nothing():
    df = pd.DataFrame({"id": ["b", "a", "c"], "status": ["fitted", "reproduced", "fitted"]})
    assert ledger.summary(df) == "3 claims: 1 reproduced, 2 fitted; 3 rows: 1 reproduced, 2 fitted"
    assert ledger.summary(pd.DataFrame({"id": [], "status": []})) == \
        "0 claims: none; 0 rows: none"


def test_claims_sorted_by_claim_and_a_single_cell_matrix_is_not_listed():
    """A matrix with one cell is one claim of one row and the summary names no matrix."""
    df = pd.DataFrame({"id": ["z", "N.r1c1", "a"],
                       "status": ["reproduced", "check", "fitted"]})
    per = ledger.claims(df)
    assert per.to_dict("list") == {"claim": ["N", "a", "z"], "status": ["check", "fitted",
                                                                         "reproduced"],
                                   "rows": [1, 1, 1]}
    assert "matrix" not in ledger.summary(df)


# ----------------------------------------------------------------------------- entry messages

def test_entry_messages_name_the_row(refs):
    with pytest.raises(KeyError, match="no reference value with id 'nope' in data/thesis_values"):
        ledger.entry(refs, "nope", 1.0, 1e-3)
    with pytest.raises(ValueError, match="^ledger row 'a' is differs-explained and needs a note"):
        ledger.entry(refs, "a", 2.0, 1e-3)
    with pytest.raises(ValueError, match="^ledger row 'a': unknown status 'guessed'$"):
        ledger.entry(refs, "a", 1.0, 1e-3, note="n", status="guessed")
    with pytest.raises(ValueError, match=r"^ledger row 'a': rounding 'floor' is not one of "
                                         r"\['round', 'truncate'\]$"):
        ledger.entry(refs, "a", 2.0, 1e-3, note="n", rounding=("floor", 1))
    with pytest.raises(ValueError, match="^ledger row 'a': cannot force 'fitted' outside "
                                         "tolerance$"):
        ledger.entry(refs, "a", 2.0, 1e-3, note="n", status="fitted")


def test_entry_row_carries_the_reference(refs):
    row = ledger.entry(refs, "a", 1, 0)
    assert row == {"id": "a", "section": "§1", "quantity": "x", "unit": "N",
                   "thesis_value": 1.0, "computed_value": 1.0, "tolerance": 0.0,
                   "status": "reproduced", "note": ""}
    assert type(row["computed_value"]) is float and type(row["tolerance"]) is float
    other = ledger.entry(refs, "a", 9.0, 0.1, note="my inputs", thesis_inputs=False)
    assert other["note"] == "my inputs"                           # a given note is kept
    assert ledger.entry(refs, "a", 9.0, 0.1, thesis_inputs=False)["note"] == \
        ledger.OTHER_INPUTS_NOTE


def test_rounding_round_half_and_truncate_of_negatives(refs):
    """round(0.96, 1) = 1.0 matches 1.0; truncate(−1.09, 1) = −1.0 (towards zero), not −1.1."""
    assert ledger.entry(refs, "a", 0.96, 1e-3, note="r", rounding=("round", 1))["status"] == \
        "rounding"
    neg = pd.DataFrame({"id": ["n"], "section": ["§"], "quantity": ["q"], "unit": ["N"],
                        "thesis_value": [-1.0]}).set_index("id")
    assert ledger.entry(neg, "n", -1.09, 1e-9, note="t", rounding=("truncate", 1))["status"] \
        == "rounding"


def test_forced_status_on_nan_and_check_boundary(refs):
    """NaN with a forced status keeps the forced one; check() at |Δ| = tolerance is a check."""
    row = ledger.entry(refs, "a", math.nan, 1e-3, note="n", status="differs-explained")
    assert row["status"] == "differs-explained"
    assert ledger.check(refs, "a", 1.25, 0.25, note="x")["status"] == "check"


# ----------------------------------------------------------------------------- references

def test_references_read_every_file_in_name_order(tmp_path):
    _write_refs(tmp_path, "b.csv", "id,section,quantity,unit,thesis_value\nb1,2,q,N,2\n")
    _write_refs(tmp_path, "a.csv", "id,section,quantity,unit,thesis_value\na1,1,q,N,1\n")
    (tmp_path / "thesis_values" / "notes.txt").write_text("not a reference")
    refs = ledger.load_references(tmp_path)
    assert list(refs.index) == ["a1", "b1"] and list(refs["file"]) == ["a.csv", "b.csv"]
    assert refs["thesis_value"].dtype == float


def test_reference_error_messages(tmp_path):
    p = _write_refs(tmp_path, "a.csv", "id,section,quantity\nx,1,q\n")
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path)
    assert e.value.message == "missing column(s) ['unit', 'thesis_value']"
    assert (e.value.file, e.value.line, e.value.field) == (str(p), 1, "unit")
    p.write_text("id,section,quantity,unit,thesis_value\nx,1,q,N,1\nx,1,q,N,2\n")
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path)
    assert e.value.message == "duplicated reference id 'x'"
    (tmp_path / "empty").mkdir()
    with pytest.raises(ledger.InputError) as e:
        ledger.load_references(tmp_path / "empty")
    assert e.value.message == "no reference files found"


# ----------------------------------------------------------------------------- parts and collate

HEADER = ",".join(ledger.LEDGER_COLUMNS)


def _part(tmp_path, name, *bodies):
    d = tmp_path / "ledger"
    d.mkdir(exist_ok=True)
    (d / name).write_text("\n".join([HEADER, *bodies]) + "\n")
    return d / name


def _row(rid, status="reproduced", thesis="1", computed="1", tol="0", note=""):
    return f"{rid},§,q,N,{thesis},{computed},{tol},{status},{note},nb"


@pytest.mark.parametrize(("body", "field", "message"), [
    (_row("a", tol="-1"), "tolerance", "ledger part: -1.0: must be ≥ 0"),
    (_row("a", thesis="x"), "thesis_value", "ledger part: 'x': not a number"),
    (_row("a", thesis=""), "thesis_value", "ledger part: empty cell [1 more problem(s): row 3 "
     "column 'thesis_value': '': not a number]"),
    (_row("a", tol="x"), "tolerance", "ledger part: 'x': not a number"),
    (_row("a", thesis="inf"), "thesis_value", "ledger part: inf: must be a finite number"),
    (_row("a", tol="nan"), "tolerance", "ledger part: nan: NaN is not allowed (must be a "
     "finite number)"),
    (_row("a", computed="-inf"), "computed_value", "ledger part: -inf: must be finite or empty"),
    (_row("a", computed="one"), "computed_value", "ledger part: 'one': not a number"),
    (_row(""), "id", "ledger part: empty cell"),
    (_row("a", status="good"), "status", "ledger part: 'good': unknown status (one of "
     "reproduced, identified, fitted, rounding, check, differs-explained, not-reproducible, "
     "other-inputs)"),
])
def test_read_part_error_names_part_row_and_column(tmp_path, body, field, message):
    p = _part(tmp_path, "p.csv", _row("ok"), body)
    with pytest.raises(ledger.InputError) as e:
        ledger.read_part(p)
    assert (e.value.file, e.value.line, e.value.field, e.value.message) == \
        (str(p), 3, field, message)


def test_read_part_values(tmp_path):
    """Numbers become floats, an empty computed value NaN, text stays text; no rows is fine."""
    p = _part(tmp_path, "p.csv", _row("a", thesis="2.5", computed="", tol="1e-3",
                                      status="not-reproducible", note="why"))
    df = ledger.read_part(p)
    assert list(df.columns) == ledger.LEDGER_COLUMNS
    assert (df["thesis_value"][0], df["tolerance"][0]) == (2.5, 1e-3)
    assert math.isnan(df["computed_value"][0]) and df["note"][0] == "why"
    assert len(ledger.read_part(_part(tmp_path, "empty.csv"))) == 0


def test_read_part_duplicate_id_names_both_rows(tmp_path):
    p = _part(tmp_path, "p.csv", _row("a"), _row("b"), _row("a"))
    with pytest.raises(ledger.InputError) as e:
        ledger.read_part(p)
    assert (e.value.line, e.value.field) == (4, "id") and "first at row 2" in e.value.message


def test_duplicate_id_across_parts_names_both(tmp_path):
    a = _part(tmp_path, "a.csv", _row("x"), _row("y"))
    b = _part(tmp_path, "b.csv", _row("z"), _row("y"))
    with pytest.raises(ledger.InputError) as e:
        ledger.collate(tmp_path)
    assert (e.value.file, e.value.line, e.value.field) == (str(b), 3, "id")
    assert e.value.message == f"ledger part: id 'y' is also in {a} row 3"
    assert not (tmp_path / "ledger.csv").exists() and not (tmp_path / "ledger.md").exists()


def test_duplicate_id_message_quotes_at_most_80_characters(tmp_path):
    long = "i" * 120
    a = _part(tmp_path, "a.csv", _row(long))
    _part(tmp_path, "b.csv", _row(long))
    with pytest.raises(ledger.InputError) as e:
        ledger.collate(tmp_path)
    assert e.value.message == f"ledger part: id {'i' * 80!r} is also in {a} row 2"


def test_collate_sorts_ids_across_parts_and_reads_only_csv(tmp_path):
    """Parts are read in name order, rows sorted by id (stable); other files are ignored; the
    outputs are results_dir/ledger.csv (the ledger columns and claim) and ledger.md."""
    _part(tmp_path, "b.csv", _row("z"), _row("M.r1c2"), _row("a"))
    _part(tmp_path, "a.csv", _row("M.r1c1"), _row("m", status="fitted", note="tilt"))
    (tmp_path / "ledger" / "README.txt").write_text("not a part")
    df = ledger.collate(tmp_path)
    assert list(df["id"]) == ["M.r1c1", "M.r1c2", "a", "m", "z"]
    assert list(df["claim"]) == ["M", "M", "a", "m", "z"]
    assert list(df.columns) == [*ledger.LEDGER_COLUMNS, "claim"]
    lines = (tmp_path / "ledger.csv").read_text().splitlines()
    assert lines[0] == HEADER + ",claim"
    assert lines[1] == "M.r1c1,§,q,N,1,1,0,reproduced,,nb,M"
    assert [ln.split(",")[0] for ln in lines[1:]] == list(df["id"])
    md = (tmp_path / "ledger.md").read_text()
    assert md == ledger.to_markdown(df)
    assert "(matrix M: 2 cells in 1 claim)" in md


def test_collate_of_no_parts(tmp_path):
    (tmp_path / "ledger").mkdir()
    df = ledger.collate(tmp_path)
    assert len(df) == 0 and list(df.columns) == [*ledger.LEDGER_COLUMNS, "claim"]
    assert (tmp_path / "ledger.csv").read_text().splitlines() == [HEADER + ",claim"]
    assert "Summary: 0 claims: none; 0 rows: none" in (tmp_path / "ledger.md").read_text()


def test_collate_part_count_limit(tmp_path, monkeypatch):
    """MAX_PARTS parts are collated, one more is refused, naming the ledger directory."""
    monkeypatch.setattr(ledger, "MAX_PARTS", 2)
    _part(tmp_path, "a.csv", _row("a"))
    _part(tmp_path, "b.csv", _row("b"))
    assert len(ledger.collate(tmp_path)) == 2
    _part(tmp_path, "c.csv", _row("c"))
    with pytest.raises(ledger.InputError) as e:
        ledger.collate(tmp_path)
    assert e.value.message == "3 ledger parts, more than 2"
    assert e.value.file == str(tmp_path / "ledger")


def test_collate_total_size_limit(tmp_path, monkeypatch):
    """The parts may add up to limits.MAX_CSV_BYTES exactly; the part that crosses it is named."""
    a = _part(tmp_path, "a.csv", _row("a"))
    b = _part(tmp_path, "b.csv", _row("b"))
    size = a.stat().st_size + b.stat().st_size
    monkeypatch.setattr(ledger.limits, "MAX_CSV_BYTES", size)
    assert len(ledger.collate(tmp_path)) == 2
    monkeypatch.setattr(ledger.limits, "MAX_CSV_BYTES", size - 1)
    with pytest.raises(ledger.InputError) as e:
        ledger.collate(tmp_path)
    assert e.value.message == f"the ledger parts exceed {size - 1:,} bytes in all"
    assert e.value.file == str(b)


def test_write_part_path_columns_and_inert_text(tmp_path, refs):
    row = ledger.entry(refs, "a", 2.0, 1e-3, note="=1+1 is not a formula")
    p = ledger.write_part([row], tmp_path, "03_nb")
    assert p == tmp_path / "ledger" / "03_nb.csv"
    lines = p.read_text().splitlines()
    assert lines == [HEADER, "a,§1,x,N,1,2,0.001,differs-explained,"
                             "'=1+1 is not a formula,03_nb"]


def test_inert_every_formula_start():
    for c in "=+-@\t\r":
        assert ledger.inert(c + "x") == "'" + c + "x"
        assert ledger.inert(ledger.inert(c + "x")) == "'" + c + "x"    # idempotent
    assert ledger.inert("x=1") == "x=1" and ledger.inert(-1.0) == -1.0


def test_write_part_of_no_rows_is_a_header(tmp_path):
    """A notebook that enters no claim still writes its part: the header only, read back as
    no rows."""
    p = ledger.write_part([], tmp_path, "09_none")
    assert p.read_text().splitlines() == [HEADER]
    assert len(ledger.read_part(p)) == 0


def test_summary_lists_every_matrix():
    df = pd.DataFrame({"id": ["A.r1c1", "A.r1c2", "B.r1c1", "B.r2c1", "B.r3c1", "x"],
                       "status": ["reproduced"] * 6})
    assert ledger.summary(df) == ("3 claims: 3 reproduced (matrix A: 2 cells in 1 claim; "
                                  "matrix B: 3 cells in 1 claim); 6 rows: 6 reproduced")


def test_read_part_field_count_error_names_the_part(tmp_path):
    p = _part(tmp_path, "p.csv", _row("a"), _row("b") + ",extra")
    with pytest.raises(ledger.InputError) as e:
        ledger.read_part(p)
    assert (e.value.file, e.value.line) == (str(p), 3)
    assert e.value.message == "ledger part: 11 fields but the header has 10"


def test_collate_refuses_an_output_linked_to_a_part_before_writing(tmp_path):
    p = _part(tmp_path, "p.csv", _row("a"))
    before = p.read_bytes()
    os.link(p, tmp_path / "ledger.md")
    with pytest.raises(ledger.InputError) as e:
        ledger.collate(tmp_path)
    assert (e.value.file, e.value.field) == (str(tmp_path / "ledger.md"), "ledger.md")
    assert e.value.message == f"is the input part p.csv ({p}); writing it would destroy it"
    assert p.read_bytes() == before and not (tmp_path / "ledger.csv").exists()


@pytest.mark.parametrize("name", ["ledger.csv", "ledger.md"])
def test_collate_write_error_names_the_output(tmp_path, monkeypatch, name):
    """A full disk while writing one output (the temporary file beside it cannot be made) is
    one InputError naming that output, not a traceback."""
    _part(tmp_path, "p.csv", _row("a"))
    real = tempfile.mkstemp

    def full(*a, prefix="", **kw):
        if prefix.startswith(f".{name}."):
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(*a, prefix=prefix, **kw)

    monkeypatch.setattr(tempfile, "mkstemp", full)
    with pytest.raises(ledger.InputError) as e:
        ledger.collate(tmp_path)
    assert e.value.field == name and e.value.file.endswith(name)
    assert "No space left on device" in e.value.message


def test_read_part_exact_columns_in_any_order(tmp_path):
    """data/README.md: the exact ledger columns, in any order; an extra one is named."""
    d = tmp_path / "ledger"
    d.mkdir()
    values = dict(zip(ledger.LEDGER_COLUMNS, _row("a").split(","), strict=True))
    cols = ledger.LEDGER_COLUMNS[::-1]
    p = d / "reversed.csv"
    p.write_text(",".join(cols) + "\n" + ",".join(values[c] for c in cols) + "\n")
    df = ledger.read_part(p)
    assert list(df.columns) == ledger.LEDGER_COLUMNS and df["id"].tolist() == ["a"]
    assert (df["thesis_value"][0], df["status"][0], df["source"][0]) == (1.0, "reproduced", "nb")
    p = d / "extra.csv"
    p.write_text(HEADER + ",extra\n" + _row("a") + ",x\n")
    with pytest.raises(ledger.InputError) as e:
        ledger.read_part(p)
    assert (e.value.file, e.value.line, e.value.field) == (str(p), 1, "extra")
    assert e.value.message.startswith("ledger part: unexpected column (expected: id, section,")


def test_reference_text_that_looks_like_numbers_stays_as_written(tmp_path):
    """id, quantity and unit are text even when every cell of the column parses as a number
    (an id 3.10 is not 3.1)."""
    _write_refs(tmp_path, "n.csv", "id,section,quantity,unit,thesis_value\n"
                "3.10,3,1.50,1,2\n3.2,3,007,2,3\n")
    refs = ledger.load_references(tmp_path)
    assert list(refs.index) == ["3.10", "3.2"]
    assert list(refs["quantity"]) == ["1.50", "007"] and list(refs["unit"]) == ["1", "2"]
