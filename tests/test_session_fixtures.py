"""The shared-notebook fixtures of conftest.py: a worker that needs every notebook skips the one
another xdist worker is executing (its lock is held) and runs the others, each once."""

from __future__ import annotations

import fcntl

import conftest


def test_a_held_notebook_is_skipped_and_the_others_run_once(tmp_path, monkeypatch):
    ran = []
    monkeypatch.setattr(conftest, "execute_notebook", lambda nb, out: ran.append(nb.stem))
    busy, done = conftest.NOTEBOOKS[0].stem, conftest.NOTEBOOKS[1].stem
    (tmp_path / f".{done}.done").touch()                    # executed earlier this session
    with open(tmp_path / f".{busy}.lock", "a") as held:     # another worker executes it now
        fcntl.flock(held, fcntl.LOCK_EX)
        conftest._run_free_notebooks(tmp_path)
    assert ran == [nb.stem for nb in conftest._longest_first(conftest.NOTEBOOKS)
                   if nb.stem not in (busy, done)]
    assert not (tmp_path / f".{busy}.done").exists()
    conftest._run_free_notebooks(tmp_path)                  # the lock is free: only it is left
    assert ran[-1] == busy and len(ran) == len(conftest.NOTEBOOKS) - 1
    conftest._run_free_notebooks(tmp_path)
    assert len(ran) == len(conftest.NOTEBOOKS) - 1          # nothing runs twice


def test_the_slowest_modules_come_first():
    class Item:
        def __init__(self, name):
            self.fspath = conftest.ROOT / "tests" / f"{name}.py"

    names = ["test_a", conftest.SLOWEST_FIRST[1], "test_b", conftest.SLOWEST_FIRST[0]]
    items = [Item(n) for n in names]
    assert [conftest._module_rank(i) for i in items] == [len(conftest.SLOWEST_FIRST), 1,
                                                         len(conftest.SLOWEST_FIRST), 0]
    items.sort(key=conftest._module_rank)
    assert [i.fspath.stem for i in items] == [names[3], names[1], "test_a", "test_b"]


def test_every_listed_module_exists():
    tests = conftest.ROOT / "tests"
    assert [n for n in conftest.SLOWEST_FIRST if not (tests / f"{n}.py").is_file()] == []


def test_the_longest_notebooks_run_first_and_none_is_lost():
    order = [nb.stem for nb in conftest._longest_first(conftest.NOTEBOOKS)]
    assert sorted(order) == sorted(nb.stem for nb in conftest.NOTEBOOKS)      # each once
    listed = [s for s in conftest.LONGEST_NOTEBOOKS_FIRST if s in order]
    assert order[:len(listed)] == listed
    assert set(conftest.LONGEST_NOTEBOOKS_FIRST) <= set(order)              # no stale name
