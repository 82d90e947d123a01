"""Result files: atomic, regular files with ordinary permissions, never over a special file."""

from __future__ import annotations

import os
import stat

import pandas as pd
import pytest

from gam.errors import InputError
from gam.io import output_path, write_csv, write_text


def test_written_file_has_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        p = write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o644


def test_symlink_is_followed_and_kept(tmp_path):
    target = tmp_path / "target.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    write_csv(pd.DataFrame({"a_mm": [1.5]}), link)
    assert link.is_symlink()
    assert target.read_text() == "a_mm\n1.5\n"


@pytest.mark.parametrize("special", ["dir", "/dev/null"])
def test_special_destinations_are_refused(tmp_path, special):
    dest = tmp_path if special == "dir" else special
    with pytest.raises(InputError, match="regular file|directory"):
        write_text(dest, "x")
    with pytest.raises(InputError):
        output_path(dest, field="--log")


def test_failed_write_leaves_nothing(tmp_path):
    class Boom(Exception):
        pass

    def bad(*a, **k):
        raise Boom

    df = pd.DataFrame({"a": [1]})
    df.to_csv = bad
    with pytest.raises(Boom):
        write_csv(df, tmp_path / "t.csv")
    assert list(tmp_path.iterdir()) == []


def test_an_output_onto_an_input_is_refused_by_name_link_or_inode(tmp_path):
    from gam.io import guard_outputs

    src = tmp_path / "s.toml"
    src.write_text("x")
    link = tmp_path / "link.parquet"
    link.symlink_to(src)
    hard = tmp_path / "hard.parquet"
    os.link(src, hard)
    for out in (src, link, hard, tmp_path / "." / "s.toml"):
        with pytest.raises(InputError, match="destroy") as e:
            guard_outputs({"--out": out}, {"SPACE.toml": src}, stdout=False)
        assert e.value.field == "--out"
    with pytest.raises(InputError, match="also the output of --out"):
        guard_outputs({"--out": tmp_path / "a", "--log": tmp_path / "a"}, stdout=False)
    ok = guard_outputs({"--out": tmp_path / "new.parquet"}, {"SPACE.toml": src}, stdout=False)
    assert ok["--out"] == tmp_path / "new.parquet"
    assert src.read_text() == "x"
