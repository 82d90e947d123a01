"""gam.tomlreader: typed TOML access whose errors name file, line and field."""

import math
import os

import pytest

from gam import limits
from gam import tomlreader as config
from gam.errors import InputError

# line numbers are written next to each line so the expected values are read off, not computed
TEXT = "\n".join([
    'name = "demo"',              # 1
    "",                           # 2
    "[axes]  # a comment",        # 3
    "count = 3",                  # 4
    "speed = 1.5",                # 5
    'mode = "fast"',              # 6
    "size = [1.0, 2.0, 3.0]",     # 7
    "flag = true",                # 8
    "",                           # 9
    "[[items]]",                  # 10
    "x = 1",                      # 11
    "",                           # 12
    "[[items]]",                  # 13
    "x = 2",                      # 14
    "y = 5",                      # 15
    "",                           # 16
    "[heads]",                    # 17
    "offsets = {0 = 1.0}",        # 18
    "",                           # 19
    "[workspace.wafer]",          # 20
    "nx = 5",                     # 21
]) + "\n"


@pytest.fixture
def doc():
    return config.parse(TEXT, "cfg/x.toml")


def _raises(fn, *a, **kw) -> InputError:
    with pytest.raises(InputError) as e:
        fn(*a, **kw)
    return e.value


def test_values_parsed(doc):
    root = doc.root()
    ax = root.table("axes")
    assert root.str("name") == "demo"
    assert ax.int("count") == 3
    # an integer where a float is expected is accepted and returned as a float
    v = ax.float("count")
    assert v == 3.0 and type(v) is float
    assert ax.float("speed", lo=0, lo_open=True, hi=2) == 1.5
    assert ax.str("mode", choices=("fast", "slow")) == "fast"
    assert ax.bool("flag") is True
    size = ax.vec("size", length=3)
    assert size.dtype == float and size.tolist() == [1.0, 2.0, 3.0]


def test_defaults_when_missing(doc):
    ax = doc.root().table("axes")
    assert ax.float("absent", 0.25) == 0.25
    assert len(doc.root().table("nothing", None)) == 0


def test_missing_key_points_at_table_header(doc):
    e = _raises(doc.root().table("axes").float, "absent")
    assert (e.file, e.line, e.field) == ("cfg/x.toml", 3, "axes.absent")
    assert "missing" in e.message and "[axes]" in e.message
    assert str(e).startswith("cfg/x.toml:3: field 'axes.absent': ")


def test_missing_top_level_key_has_no_line(doc):
    e = _raises(doc.root().str, "absent")
    assert (e.line, e.field) == (None, "absent") and "top level" in e.message


def test_missing_required_table(doc):
    e = _raises(doc.root().table, "nothing")
    assert e.field == "nothing" and "missing required table" in e.message


@pytest.mark.parametrize("key, kind, line, words", [
    ("speed", "int", 5, "expected an integer"),      # 1.5 is not a count
    ("flag", "int", 8, "expected an integer"),       # true is not a count either
    ("flag", "float", 8, "expected a number"),
    ("mode", "float", 6, "expected a number"),
    ("count", "str", 4, "expected a string"),
    ("count", "bool", 4, "expected true or false"),
    ("mode", "vec", 6, "expected an array of numbers"),
])
def test_wrong_type(doc, key, kind, line, words):
    e = _raises(getattr(doc.root().table("axes"), kind), key)
    assert (e.line, e.field) == (line, f"axes.{key}") and words in e.message


@pytest.mark.parametrize("kw, words", [
    (dict(lo=2.0), "≥ 2.0"),
    (dict(lo=1.5, lo_open=True), "> 1.5"),
    (dict(hi=1.0), "≤ 1.0"),
])
def test_out_of_range(doc, kw, words):
    e = _raises(doc.root().table("axes").float, "speed", **kw)
    assert (e.line, e.field) == (5, "axes.speed") and words in e.message


def test_choices_and_vector_checks(doc):
    ax = doc.root().table("axes")
    e = _raises(ax.str, "mode", choices=("slow",))
    assert e.line == 6 and "'fast' is not one of 'slow'" in e.message
    e = _raises(ax.vec, "size", length=2)
    assert e.line == 7 and "expected 2 numbers, got 3" in e.message
    e = _raises(ax.vec, "size", lo=1.0, lo_open=True)
    assert e.line == 7 and "> 1.0" in e.message


def test_non_finite_numbers_rejected():
    t = config.parse("a = nan\nb = [1.0, inf]\n", "f.toml").root()
    e = _raises(t.float, "a")
    assert (e.line, e.field) == (1, "a") and "finite" in e.message
    e = _raises(t.vec, "b")
    assert (e.line, e.field) == (2, "b") and "finite" in e.message


def test_unknown_key(doc):
    allowed = {"count": True, "speed": True, "mode": False, "size": False}
    e = _raises(doc.root().table("axes").keys, allowed)
    assert (e.line, e.field) == (8, "axes.flag") and "unknown key 'flag'" in e.message


def test_missing_key_check(doc):
    ax = doc.root().table("axes")
    allowed = dict.fromkeys(ax, False) | {"needed": True}
    e = _raises(ax.keys, allowed)
    assert (e.line, e.field) == (3, "axes.needed")
    ax.keys(dict.fromkeys(ax, True) | {"optional": False})  # passes


def test_array_of_tables_lines(doc):
    items = doc.root().tables("items")
    # the second [[items]] (index 1) starts on line 13; its y on line 15
    e = _raises(items[1].keys, {"x": True})
    assert (e.line, e.field) == (15, "items[1].y")
    e = _raises(items[1].float, "z")
    assert (e.line, e.field) == (13, "items[1].z")
    e = _raises(items[0].str, "x")
    assert (e.line, e.field) == (11, "items[0].x")


def test_dotted_and_inline_tables(doc):
    wafer = doc.root().table("workspace").table("wafer")
    e = _raises(wafer.int, "nx", lo=6)
    assert (e.line, e.field) == (21, "workspace.wafer.nx")
    # an inline table has no header of its own: point at the key that holds it
    offsets = doc.root().table("heads").table("offsets")
    e = _raises(offsets.str, "0")
    assert (e.line, e.field) == (18, "heads.offsets.0")


def test_table_of_wrong_type(doc):
    e = _raises(doc.root().table, "name")
    assert (e.line, e.field) == (1, "name") and "expected a table" in e.message


def test_invalid_toml_gives_line():
    text = "a = 1\n[t]\nb = = 2\n"
    e = _raises(config.parse, text, "bad.toml")
    assert (e.file, e.line) == ("bad.toml", 3)
    assert e.message.startswith("invalid TOML: ") and "column" in e.message
    assert "at line" not in e.message  # the line lives in e.line, not twice in the text
    assert str(e).startswith("bad.toml:3: invalid TOML")


def test_invalid_toml_at_end_of_document():
    # an unclosed array is only detected at the end: the line is the last one
    e = _raises(config.parse, "a = 1\nb = [\n", "bad.toml")
    assert e.line == 2 and "invalid TOML" in e.message


def test_duplicate_key_is_invalid_toml():
    e = _raises(config.parse, "a = 1\na = 2\n", "dup.toml")
    assert e.line == 2


def test_load_file_errors(tmp_path):
    e = _raises(config.load, tmp_path / "none.toml")
    assert "no such file" in e.message and e.file.endswith("none.toml")
    e = _raises(config.load, tmp_path)
    assert "is a directory" in e.message
    latin = tmp_path / "latin.toml"
    latin.write_bytes('a = 1\nname = "caf\xe9"\n'.encode("latin-1"))
    e = _raises(config.load, latin)
    assert "not UTF-8" in e.message and "0xe9" in e.message and e.line == 2


def test_load_reads_file(tmp_path):
    p = tmp_path / "ok.toml"
    p.write_text("[g]\nmu = 0.3\n", encoding="utf-8")
    d = config.load(p)
    assert d.path == p and math.isclose(d.root().table("g").float("mu"), 0.3)


def test_machine_profile_rejects_misspelt_key(tmp_path):
    """A misspelt optional key must not silently fall back to its default."""
    from gam.emulator.machine import load_profile

    p = tmp_path / "m.toml"
    p.write_text('name = "x"\n[events]\npick_hieght_mm = 0.4\n')
    with pytest.raises(InputError) as e:
        load_profile(p)
    assert e.value.line == 3 and e.value.field == "events.pick_hieght_mm"


def test_placement_model_rejects_misspelt_key(tmp_path):
    from gam.emulator.outcome import load_models

    p = tmp_path / "pm.toml"
    p.write_text('[defaults]\nplay_mn = 0.1\n[surface]\nplay_mm = 0.2\n')
    with pytest.raises(InputError) as e:
        load_models(p)
    assert e.value.line == 2 and e.value.field == "defaults.play_mn"


# ----------------------------------------------------------------------------- Table views
def test_table_view_values_and_paths(doc):
    root = doc.root()
    assert root.str("name") == "demo" and root.field("name") == "name"
    ax = root.table("axes")
    assert ax.int("count", lo=1, hi=3) == 3
    v = ax.float("count")
    assert v == 3.0 and type(v) is float
    assert ax.float("speed", lo=0, lo_open=True, hi=2, hi_open=True) == 1.5
    assert ax.str("mode", choices=("fast", "slow")) == "fast"
    assert ax.bool("flag") is True
    assert ax.vec("size", length=3).tolist() == [1.0, 2.0, 3.0]
    assert ax.float("absent", 0.25) == 0.25 and ax.vec("absent", None) is None
    assert "count" in ax and "absent" not in ax and len(ax) == 5
    wafer = root.table("workspace").table("wafer")
    assert wafer.field("nx") == "workspace.wafer.nx" and wafer.line("nx") == 21


def test_table_view_errors_name_file_line_field(doc):
    ax = doc.root().table("axes")
    e = _raises(ax.float, "speed", hi=1.5, hi_open=True)
    assert (e.file, e.line, e.field) == ("cfg/x.toml", 5, "axes.speed") and "< 1.5" in e.message
    assert str(e).startswith("cfg/x.toml:5: field 'axes.speed': ")
    e = _raises(ax.int, "count", lo=4)
    assert (e.line, e.field) == (4, "axes.count") and "≥ 4" in e.message
    e = _raises(ax.float, "absent")
    assert (e.line, e.field) == (3, "axes.absent") and "[axes]" in e.message
    e = _raises(doc.root().table, "nothing")
    assert e.field == "nothing" and "missing required table" in e.message


def test_tables_give_indexed_paths_and_lines(doc):
    items = doc.root().tables("items")
    assert [t.name for t in items] == ["items[0]", "items[1]"]
    e = _raises(items[1].keys, {"x": True})
    assert (e.line, e.field) == (15, "items[1].y")
    e = _raises(items[1].str, "x")
    assert (e.line, e.field) == (14, "items[1].x")
    e = _raises(items[0].float, "z")
    assert (e.line, e.field) == (10, "items[0].z")
    e = _raises(doc.root().tables, "axes")
    assert e.field == "axes" and "[[axes]]" in e.message


def test_nested_table_under_an_array_element_points_at_its_element():
    text = "[[c]]\nx = 1\n[[c]]\nx = 2\n[c.f]\nk = 1\nj = true\n"
    d = config.parse(text, "n.toml")
    f = d.root().tables("c")[1].table("f")
    e = _raises(f.float, "j")
    # the field path is exact; the line is the element's (no key-level line for [c.f])
    assert e.field == "c[1].f.j" and e.line == 3


def test_absent_optional_table_gives_defaults(doc):
    opt = doc.root().table("nothing", None)
    assert opt.float("x", 1.5) == 1.5 and opt.field("x") == "nothing.x"
    e = _raises(opt.float, "x")
    assert e.field == "nothing.x" and "missing" in e.message


def test_inline_table_lines(doc):
    offsets = doc.root().table("heads").table("offsets")
    e = _raises(offsets.str, "0")
    assert (e.line, e.field) == (18, "heads.offsets.0")


@pytest.mark.parametrize("value, words", [
    ("nan", "finite"), ("inf", "finite"), ("-inf", "finite"), ("1e-320", "normal"),
    ("-4e-310", "normal"), ("[1.0, 1e-320]", "normal"), ("[1.0, nan]", "finite"),
])
def test_non_finite_and_subnormal_numbers_rejected(value, words):
    t = config.parse(f"a = {value}\n", "f.toml").root()
    getter = t.vec if value.startswith("[") else t.float
    e = _raises(getter, "a")
    assert (e.line, e.field) == (1, "a") and words in e.message


def test_zero_and_smallest_normal_accepted():
    t = config.parse("a = 0.0\nb = 2.2250738585072014e-308\n").root()
    assert t.float("a") == 0.0 and t.float("b") > 0


def test_strs_and_keys():
    t = config.parse('a = "M7"\nb = ["M7", "M8"]\nc = [1]\n', "s.toml").root()
    assert t.strs("a") == ("M7",) and t.strs("b") == ("M7", "M8") and t.strs("z", ()) == ()
    assert _raises(t.strs, "c").line == 3
    assert t.keys({"a": True, "b": False, "c": False, "d": False}) is t
    e = _raises(t.keys, {"a": True, "b": True, "c": True, "d": True})
    assert e.field == "d" and e.line is None and "top level" in e.message


def test_integers_outside_int64_are_refused_at_their_line():
    e = _raises(config.parse, "a = 1\n[t]\nb = 1" + "0" * 400 + "\n", "big.toml")
    assert e.line == 3 and e.field == "t.b" and "64-bit" in e.message
    e = _raises(config.parse, "a = 1\nb = 9" + "9" * 5000 + "\n", "huge.toml")
    assert e.line == 2 and "5001 digits" in e.message
    assert config.parse("a = 9223372036854775807\n").data["a"] == 2**63 - 1


@pytest.mark.parametrize("depth", [40, 1000, 100_000])
def test_deep_nesting_is_refused_not_a_recursion_error(depth):
    e = _raises(config.parse, "a = 1\nx = " + "[" * depth + "]" * depth + "\n", "deep.toml")
    assert e.line == 2 and "nested more than" in e.message


def test_special_files_and_oversized_files_are_refused_before_reading(tmp_path):
    fifo = tmp_path / "p.toml"
    os.mkfifo(fifo)
    assert "FIFO" in _raises(config.load, fifo).message
    assert "device" in _raises(config.load, "/dev/zero").message
    big = tmp_path / "big.toml"
    big.write_bytes(b"# x\n" * (limits.MAX_TOML_BYTES // 4 + 1))
    assert "bytes, more than" in _raises(config.load, big).message
    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    assert "symbolic link loop" in _raises(config.load, loop).message
