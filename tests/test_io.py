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
