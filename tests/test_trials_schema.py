"""Trial CSV schemas (gam.trials.schemas): every malformed file in tests/data/malformed ends in
InputError naming the file, the CSV row (header = row 1) and the column."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from gam.errors import InputError
from gam.trials import schemas

MALFORMED = Path(__file__).parent / "data" / "malformed"

# file -> (CSV row, column or None, words the message must contain)
CASES = {
    "placement_missing_column.csv": (1, "theta_error_deg", "missing column"),
    "placement_misspelled_column.csv": (1, "trail", "did you mean 'trial'"),
    "placement_extra_column.csv": (1, "operator", "unexpected column"),
    "placement_text_in_numeric.csv": (4, "x_error_mm", "not a number"),
    "placement_empty_cell.csv": (3, "y_error_mm", "empty cell"),
    "placement_empty_file.csv": (1, None, "empty"),
    "placement_header_only.csv": (2, None, "no data rows"),
    "placement_duplicate_key.csv": (5, "trial", "first at row 2"),
    "placement_invalid_gripper.csv": (3, "gripper", "did you mean 'four_point'"),
    "placement_nan.csv": (2, "theta_error_deg", "NaN"),
    "placement_inf.csv": (3, "x_error_mm", "finite"),
    "placement_trial_zero.csv": (2, "trial", "≥ 1"),
    "placement_trial_float.csv": (2, "trial", "not an integer"),
    "placement_theta_out_of_range.csv": (3, "theta_error_deg", "180"),
    "placement_ragged_row.csv": (3, None, "6 fields but the header has 5"),
    "placement_blank_line_inside.csv": (3, "gripper", "empty cell"),
    "pull_negative_force.csv": (4, "force_N", "negative"),
    "pull_duplicate_sample.csv": (4, "sample", "duplicated key (gripper, trial, sample)"),
    "pull_text_displacement.csv": (3, "displacement_mm", "not a number"),
    "pull_missing_column.csv": (1, "displacement_mm", "missing column"),
    "pull_negative_sample.csv": (2, "sample", "≥ 0"),
    "pull_header_only.csv": (2, None, "no data rows"),
    "pull_invalid_gripper.csv": (2, "gripper", "did you mean 'surface'"),
}


def _loader(name):
    return schemas.load_pull if name.startswith("pull") else schemas.load_placement


def test_corpus_is_complete():
    assert sorted(p.name for p in MALFORMED.glob("*.csv")) == sorted(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_file_names_file_row_column(name):
    row, col, words = CASES[name]
    path = MALFORMED / name
    with pytest.raises(InputError) as ei:
        _loader(name)(path)
    err = ei.value
    assert err.file == str(path)
    assert err.line == row, str(err)
    assert err.field == col, str(err)
    assert words in str(err), str(err)
    assert "\n" not in str(err)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        schemas.load_placement(tmp_path / "nope.csv")


def _write(tmp_path, text, name="f.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


H = "gripper,trial,x_error_mm,y_error_mm,theta_error_deg\n"


def test_good_placement_types_and_tolerated_whitespace(tmp_path):
    # column order free, spaces around cells, trailing blank lines, CRLF line ends
    p = _write(tmp_path, "trial, gripper ,x_error_mm,y_error_mm,theta_error_deg\r\n"
               " 2 ,four_point, -0.05 ,1e-2,-180\r\n1,surface,0,0,180\r\n\r\n\r\n")
    df = schemas.load_placement(p)
    assert list(df.columns) == list(schemas.PLACEMENT_SPEC)
    assert df["trial"].dtype == "int64" and df["x_error_mm"].dtype == "float64"
    assert df.loc[0, "x_error_mm"] == -0.05 and df.loc[0, "y_error_mm"] == 0.01
    assert df.loc[0, "theta_error_deg"] == -180.0            # the bound itself is allowed


def test_all_problems_counted_first_reported(tmp_path):
    p = _write(tmp_path, H + "surface,1,x,0,0\nsurface,2,0,y,0\nsurface,3,0,0,z\n")
    with pytest.raises(InputError) as ei:
        schemas.load_placement(p)
    assert ei.value.line == 2 and ei.value.field == "x_error_mm"
    assert "2 more problem(s)" in str(ei.value)


def test_same_key_in_different_grippers_is_fine(tmp_path):
    p = _write(tmp_path, H + "surface,1,0,0,0\nfour_point,1,0,0,0\n")
    assert len(schemas.load_placement(p)) == 2


def test_pull_sorted_by_key(tmp_path):
    p = _write(tmp_path, "gripper,trial,sample,displacement_mm,force_N\n"
               "four_point,2,0,0,0\nfour_point,1,1,0.01,0.02\nfour_point,1,0,0,0\n")
    df = schemas.load_pull(p)
    assert list(zip(df.trial, df["sample"], strict=True)) == [(1, 0), (1, 1), (2, 0)]


def test_header_named_twice(tmp_path):
    p = _write(tmp_path, "gripper,trial,trial,x_error_mm,y_error_mm,theta_error_deg\n")
    with pytest.raises(InputError) as ei:
        schemas.load_placement(p)
    assert ei.value.line == 1 and ei.value.field == "trial"


def test_in_memory_validation():
    df = pd.DataFrame({"gripper": ["surface"], "trial": [0], "x_error_mm": [0.0],
                       "y_error_mm": [0.0], "theta_error_deg": [0.0]})
    with pytest.raises(InputError) as ei:
        schemas.validate_placement(df, "emulator")
    assert ei.value.line == 2 and ei.value.field == "trial"


def test_shipped_data_passes(root):
    assert len(schemas.load_placement(root / "data" / "trials" / "placement.csv")) == 30
    assert len(schemas.load_pull(root / "data" / "trials" / "pull.csv")) > 0


def test_readme_documents_every_column(root):
    text = (root / "data" / "README.md").read_text(encoding="utf-8")
    for cols in (schemas.PLACEMENT_SPEC, schemas.PULL_SPEC):
        for c in cols:
            assert f"`{c}`" in text


def test_any_gripper_name_is_valid(tmp_path):
    # a gripper is any grasp file: names beyond the thesis' three load, in display order
    p = _write(tmp_path, H + "my-gripper_2,1,0.1,0,0\nfour_point,1,0,0,0\nAlpha,1,0,0,0\n")
    df = schemas.load_placement(p)
    assert set(df["gripper"]) == {"my-gripper_2", "four_point", "Alpha"}


@pytest.mark.parametrize("bad", ["2point", "four point", "_x", "x.y", "é"])
def test_invalid_gripper_identifier_names_row_and_field(tmp_path, bad):
    p = _write(tmp_path, H + f"surface,1,0,0,0\n{bad},1,0,0,0\n")
    with pytest.raises(InputError) as ei:
        schemas.load_placement(p)
    assert (ei.value.line, ei.value.field) == (3, "gripper")
    assert "not a gripper name" in str(ei.value) and "\n" not in str(ei.value)


def test_schema_columns_are_the_shared_placement_record():
    from gam.placement import PLACEMENT_COLUMNS

    assert list(schemas.PLACEMENT_SPEC) == PLACEMENT_COLUMNS


def test_data_readme_documents_the_schemas_as_enforced():
    """data/README.md's column tables are the schema specifications themselves (regenerating
    them changes nothing), and a README without a table's markers is refused."""
    from gam.trials.schemas import readme_with_schemas

    readme = (Path(__file__).resolve().parents[1] / "data" / "README.md").read_text(encoding="utf-8")
    assert readme_with_schemas(readme) == readme
    assert "| `force_N` | float | N |" in readme
    with pytest.raises(ValueError, match="schema:pull"):
        readme_with_schemas(readme.replace("<!-- /schema:pull -->", ""))


def test_a_misspelt_column_says_the_expected_one_is_missing(tmp_path):
    """One misspelt header gives two problems: the unknown column (first, with the suggestion)
    and the expected column now missing — the second is named as missing, not just listed."""
    from gam.errors import InputError
    from gam.trials.schemas import load_placement

    f = tmp_path / "mis.csv"
    f.write_text("gripper,trial,x_eror_mm,y_error_mm,theta_error_deg\nmine,1,0.1,0,0\n")
    with pytest.raises(InputError) as e:
        load_placement(f)
    msg = str(e.value)
    assert "did you mean 'x_error_mm'" in msg and "column 'x_error_mm': missing column" in msg


def test_schema_constants_are_built_once_on_first_use_and_a_rebound_one_is_kept():
    from gam import csvtable

    calls = []
    ns = {"__name__": "some.module"}
    first = csvtable.FirstUse(ns, {"A": lambda: calls.append("A") or object()})
    assert "A" not in ns and calls == []                 # nothing built before it is asked for
    a = first("A")
    assert first.module_getattr("A") is a is ns["A"] and calls == ["A"]
    ns["A"] = "rebound"
    assert first("A") == "rebound" and calls == ["A"]
    with pytest.raises(AttributeError, match="'some.module' has no attribute 'B'"):
        first.module_getattr("B")
    assert schemas.PULL_SCHEMA is schemas._schema("PULL_SCHEMA")
