"""Hostile input for gam gws, plate, trials, design and ledger: every run ends cleanly.

Each case runs ``gam ...`` in a child process under limits: 10 s of CPU (RLIMIT_CPU: the
machine is shared, so CPU time, not wall time, is what a case costs; a wall clock of 60 s
catches a process that sleeps), and memory: an address-space limit of 1 GiB (2.5 GiB for
``design``, whose Dask cluster maps more than it uses) and a peak resident set of at most 1 GiB
read from ``wait4``. The outcome must be exit status 0 or 2 (as the case says), no "Traceback",
on failure exactly one line on stderr, and no process of the case's left running. The regular
files a case names are compared before and after: no command may change one. The corpus is
``tests/data/hostile/``; hypothesis adds mutations of the shipped files, run in-process (the
same loaders, without a Python start-up per example).

The children are forked by a fork server (tests/fork_server.py) that has imported gam and its
dependencies once: a refused case costs ~0.02 s of CPU instead of ~1.8 s of Python start-up and
imports. It runs ``gam/__main__.py`` as ``python -m gam`` does, with the interpreter's exit
semantics; :func:`test_entry_point_agrees_with_fork_server` runs one case per command as a real
``python -m gam`` too (the entry point under the limits) and requires the same status and
stderr, and :func:`test_fork_server_catches_failures` shows that each check can fail through
the server. ``GAM_FUZZ_FRESH=1`` runs every case both ways and compares them (worth doing after
a change to what gam imports; 2026-12-18: all 105 agree).

The limits stay absolute, as for ``python -m gam``. A child starts with the server's 0.63 GiB
of mappings, what a fresh ``gam plate`` or ``gam design`` maps too (a refused ``gam gws`` maps
0.1 GiB, ``gam trials`` 0.35 GiB), so a forked case has no more room than a fresh one. Not
"1 GiB above the server": pyarrow's mimalloc first tries to reserve a 1 GiB arena, which fails
under the absolute limit (it then takes 128 MiB) but just fits in that headroom and leaves
nothing, and pyarrow fails "malloc of size 64". The peak RSS of a forked child counts the
anonymous pages it inherits (~0.17 GiB; the self-test asserts less than half the limit and that
growth shows), as that of a ``python -m gam`` started from pytest counts the pytest worker's
(fork before exec; measured: 529 MiB from a 536 MiB parent), which grows with whatever the
worker ran before; the server's is the same for every case.
"""

from __future__ import annotations

import os
import resource
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path
from typing import NamedTuple

import pytest
from fork_server import Zygote
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gam import cli

#: Slow tier (every command in a subprocess under time and memory limits): make test only.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
HOSTILE = ROOT / "tests" / "data" / "hostile"
FOUR = ROOT / "data" / "grasps" / "four_point.toml"
PLACEMENT = ROOT / "data" / "trials" / "placement.csv"
TINY = ROOT / "tests" / "data" / "design" / "tiny.toml"
PY = sys.executable
CPU_S = 10
WALL_S = 60
GIB = 1 << 30
#: Every case also as a real ``python -m gam``, compared (slow: ~2 s each).
BOTH_WAYS = os.environ.get("GAM_FUZZ_FRESH") == "1"


class Outcome(NamedTuple):
    """What a case did: exit status, stderr, CPU seconds, peak RSS (bytes) and whether
    processes it started outlived it."""

    status: int
    stderr: str
    cpu_s: float
    max_rss: int
    leftovers: bool = False


def _address_space(argv) -> int:
    """RLIMIT_AS of a case, bytes."""
    return int(2.5 * GIB) if argv[0] == "design" else GIB


def _inputs(argv, cwd: Path) -> dict:
    """The bytes of every regular file among ``argv`` (special files are never read)."""
    files = {}
    for arg in argv:
        path = cwd / arg
        try:
            if stat.S_ISREG(path.stat().st_mode):
                files[path] = path.read_bytes()
        except OSError:
            pass                         # a loop, a name too long, no such file
    return files


@pytest.fixture(scope="module")
def zygote(tmp_path_factory):
    """A fork server for this module's cases (one per xdist worker: --dist loadscope)."""
    server = Zygote(ROOT, tmp_path_factory.mktemp("fork-server") / "server.log")
    yield server
    server.close()


@pytest.fixture(scope="module")
def gam(zygote):
    """``gam(*args, cwd=...)``: the :class:`Outcome` of ``gam *args`` forked by the server."""
    def run(*args, cwd: Path = ROOT) -> Outcome:
        argv = [str(a) for a in args]
        before = _inputs(argv, cwd)
        err = cwd / ".fuzz-stderr"
        reply = zygote.run(argv=argv, cwd=str(cwd), stderr=str(err), cpu_s=CPU_S,
                           wall_s=WALL_S, address_space=_address_space(argv))
        outcome = _outcome(reply, err)
        assert _inputs(argv, cwd) == before, f"gam {' '.join(argv)} changed an input"
        if BOTH_WAYS:
            fresh = run_fresh(*argv, cwd=cwd)
            assert (fresh.status, fresh.stderr) == outcome[:2], (fresh, outcome)
        return outcome
    return run


def _outcome(reply: dict, err: Path) -> Outcome:
    text = err.read_text(errors="replace")
    err.unlink()
    return Outcome(reply["status"], text, reply["cpu_s"], reply["max_rss"], reply["leftovers"])


def _limits(address_space: int):
    def apply():
        resource.setrlimit(resource.RLIMIT_CPU, (CPU_S, CPU_S + 1))
        resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))
    return apply


def run_fresh(*args, cwd: Path = ROOT) -> Outcome:
    """The :class:`Outcome` of a real ``python -m gam *args`` under the limits (the address
    space absolute: the process starts empty)."""
    argv = [str(a) for a in args]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with open(os.devnull, "w") as out, open(cwd / ".fuzz-stderr", "w+") as err:
        p = subprocess.Popen([PY, "-m", "gam", *argv], cwd=cwd, stdin=subprocess.DEVNULL,
                             stdout=out, stderr=err, env=env,
                             preexec_fn=_limits(_address_space(argv)))
        deadline = time.monotonic() + WALL_S
        while True:
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                os.kill(p.pid, signal.SIGKILL)
                pid, status, usage = os.wait4(p.pid, 0)
                break
            time.sleep(0.05)
        err.seek(0)
        text = err.read()
    (cwd / ".fuzz-stderr").unlink()
    return Outcome(os.waitstatus_to_exitcode(status), text, usage.ru_utime + usage.ru_stime,
                   usage.ru_maxrss * 1024)


def check(result: Outcome, allowed=(0, 2)):
    """``result``'s stderr, after asserting that it ended cleanly within the limits."""
    rc, err, cpu, rss, leftovers = result
    assert rc in allowed, f"exit {rc} (allowed {allowed}); stderr: {err[-2000:]}"
    assert "Traceback" not in err, err[-2000:]
    if rc != 0:
        assert err.count("\n") == 1 and err.endswith("\n"), f"not one line: {err!r}"
    assert cpu <= CPU_S, f"{cpu:.1f} s of CPU"
    assert rss <= GIB, f"peak RSS {rss / GIB:.2f} GiB"
    assert not leftovers, "processes it started were still running (killed)"
    return err


def _snapshot(paths):
    return {p: Path(p).read_bytes() for p in paths if Path(p).is_file()}


# ------------------------------------------------------------------------------------------
# the corpus: (id, argv, allowed exit statuses)

def _h(name):
    return HOSTILE / name


GRASPS = sorted(p.name for p in HOSTILE.glob("grasp_*.toml"))
SPACES = sorted(p.name for p in HOSTILE.glob("space_*.toml"))
TRIALS = sorted(p.name for p in HOSTILE.glob("placement_*.csv"))
#: Corpus files that are valid input in an unusual spelling (must work, exit 0).
VALID = {"placement_cr_only.csv"}

ARGS = [
    ("plate-size-tiny", ["plate", "--size", "1e-300", "5"]),
    ("plate-thickness-tiny", ["plate", "--thickness", "1e-300"]),
    ("plate-mesh-1e6", ["plate", "--mesh", "1000000", "--points", "corners"]),
    ("plate-mesh-200", ["plate", "--mesh", "200", "--points", "corners"]),
    ("plate-size-nan", ["plate", "--size", "nan", "5"]),
    ("plate-load-huge", ["plate", "--total-load", "1e308"]),
    ("plate-points-many", ["plate", "--points", ",".join(["1:1"] * 1000)]),
    ("trials-seed-negative", ["trials", "placement", PLACEMENT, "--seed", "-1"]),
    ("trials-bootstrap-1e9", ["trials", "placement", PLACEMENT, "--bootstrap", "1000000000"]),
    ("trials-bootstrap-1e7", ["trials", "placement", PLACEMENT, "--bootstrap", "10000000"]),
    ("trials-compare-long", ["trials", "placement", PLACEMENT, "--compare", "g" * 300]),
    ("design-seed-negative", ["design", "sweep", TINY, "--n", "4", "--out", "o.parquet",
                              "--seed", "-1"]),
    ("design-n-1e12", ["design", "sweep", TINY, "--n", "1000000000000", "--out", "o.parquet"]),
    ("design-workers-256", ["design", "sweep", TINY, "--n", "4", "--out", "o.parquet",
                            "--workers", "256"]),
    ("design-population-1e9", ["design", "optimize", TINY, "--population", "1000000000",
                               "--out", "o.parquet"]),
    ("design-generations-1e9", ["design", "optimize", TINY, "--generations", "1000000000",
                                "--out", "o.parquet"]),
    # numbers Python takes and gam does not: non-ASCII digits, subnormals (gam.commands.ascii_*)
    ("plate-mesh-arabic", ["plate", "--mesh", "\u0661\u0662"]),
    ("plate-load-subnormal", ["plate", "--total-load", "5e-324"]),
    ("trials-bootstrap-arabic", ["trials", "placement", PLACEMENT, "--bootstrap", "\u0661"]),
    ("trials-tol-subnormal", ["trials", "placement", PLACEMENT, "--position-tol-mm", "5e-324"]),
    ("design-n-fullwidth", ["design", "sweep", TINY, "--n", "\uff14", "--out", "o.parquet"]),
    ("emulate-wafer-arabic", ["emulate", ROOT / "data" / "gcode" / "appendix_a3.gcode",
                              "--wafer", "\u0662\u0665\u0660,250"]),
    ("gws-samples-arabic", ["gws", FOUR, "--uncertainty", "thesis_like", "--samples",
                            "\u0661\u0660"]),
] + [(f"design-scheduler-{i}", ["design", "sweep", TINY, "--n", "4", "--out", "o.parquet",
                                "--scheduler", a])
     for i, a in enumerate(["garbage", "tls://127.0.0.1:8786", "inproc://x", "ucx://h:1",
                            "tcp://127.0.0.1:1", "tcp://127.0.0.1:\u0661\u0662"])]

#: A representative case per command and failure class, run on every test run; the whole
#: corpus is marked slow.
QUICK = {"grasp_force_bound_1e200.toml", "grasp_nesting_800.toml", "grasp_mu_1e308.toml",
         "space_placement_gripper_nonexistent.toml", "placement_error_1e308.csv",
         "plate-mesh-1e6", "trials-bootstrap-1e9", "design-scheduler-4"}


def _mark(name):
    return [] if name in QUICK else [pytest.mark.slow]


@pytest.mark.parametrize("name", [pytest.param(n, marks=_mark(n)) for n in GRASPS])
def test_gws_corpus(name, tmp_path, gam):
    allowed = (0, 2)
    check(gam("gws", _h(name), "--json", "--listing", cwd=tmp_path), allowed)


@pytest.mark.parametrize("name", [pytest.param(n, marks=_mark(n)) for n in GRASPS[:4]])
def test_gws_corpus_linf(name, tmp_path, gam):
    check(gam("gws", _h(name), "--model", "Linf", cwd=tmp_path))


@pytest.mark.parametrize("name", [pytest.param(n, marks=_mark(n)) for n in SPACES])
def test_design_corpus(name, tmp_path, gam):
    err = check(gam("design", "sweep", _h(name), "--n", "4", "--out", "o.parquet",
                        "--json", cwd=tmp_path), (2,))
    assert name.removeprefix("space_").removesuffix(".toml") and err.startswith("gam design")


@pytest.mark.parametrize("name", [pytest.param(n, marks=_mark(n)) for n in TRIALS])
def test_trials_corpus(name, tmp_path, gam):
    allowed = (0,) if name in VALID else (2,)
    check(gam("trials", "placement", _h(name), "--bootstrap", "100", cwd=tmp_path), allowed)


@pytest.mark.parametrize("case, argv", [pytest.param(c, a, marks=_mark(c)) for c, a in ARGS])
def test_argument_corpus(case, argv, tmp_path, gam):
    check(gam(*argv, cwd=tmp_path), (2,))


# ------------------------------------------------------------------------------------------
# the fork server itself: the real entry point agrees with it, and its checks can fail

#: One refused case per command (from the corpus), also run as a real ``python -m gam``.
FRESH = {
    "gws": ["gws", _h("grasp_mu_1e308.toml"), "--json", "--listing"],
    "plate": ["plate", "--mesh", "1000000", "--points", "corners"],
    "trials": ["trials", "placement", _h("placement_error_1e308.csv"), "--bootstrap", "100"],
    "design": ["design", "sweep", _h("space_placement_gripper_nonexistent.toml"), "--n", "4",
               "--out", "o.parquet"],
    "ledger": ["ledger", "collate", "."],
    "emulate": ["emulate", ROOT / "data" / "gcode" / "appendix_a3.gcode", "--wafer",
                "\u0662\u0665\u0660,250"],
}


@pytest.mark.parametrize("command", FRESH)
def test_entry_point_agrees_with_fork_server(command, tmp_path, gam):
    (tmp_path / "ledger").mkdir()
    (tmp_path / "ledger" / "p.csv").write_bytes(PARTS["extra_fields"])
    fresh = run_fresh(*FRESH[command], cwd=tmp_path)
    forked = gam(*FRESH[command], cwd=tmp_path)
    assert check(fresh, (2,)) == check(forked, (2,))
    assert forked.status == fresh.status


def test_fork_server_catches_failures(zygote, tmp_path):
    err = tmp_path / "stderr"

    def run(code, space=GIB):
        return _outcome(zygote.run(code=code, cwd=str(tmp_path), stderr=str(err), cpu_s=1,
                                   wall_s=3.0, address_space=space, grace_s=0.2), err)

    # an exception escaping gam/__main__.py: a traceback and exit status 1, as python -m gam
    broken = run("import runpy, sys\nimport gam.cli\nsys.argv = ['gam', 'gws']\n"
                 "gam.cli.main = lambda argv=None: 1 / 0\n"
                 "runpy.run_module('gam', run_name='__main__', alter_sys=True)")
    assert broken.status == 1 and broken.stderr.startswith("Traceback")
    assert "ZeroDivisionError" in broken.stderr
    with pytest.raises(AssertionError, match="exit 1"):
        check(broken)
    assert run("import sys; sys.exit('two\\nlines')")[:2] == (1, "two\nlines\n")
    with pytest.raises(AssertionError, match="not one line"):
        check(run("import sys; sys.exit('two\\nlines')"), (1,))
    assert run("import sys; sys.exit(2)").status == 2
    assert run("print('to /dev/null')")[:2] == (0, "")
    # a child spinning is stopped by RLIMIT_CPU (SIGXCPU), one sleeping by the wall clock
    spin = run("while True: pass")
    assert spin.status == -signal.SIGXCPU and 0.9 <= spin.cpu_s < 2    # tick accounting
    sleeper = zygote.run(code="import time; time.sleep(60)", cwd=str(tmp_path),
                         stderr=str(err), cpu_s=1, wall_s=0.5, address_space=GIB)
    assert sleeper["killed"] and sleeper["status"] == -signal.SIGKILL
    # a process the child started and left running is reported (and killed)
    orphan = run("import os, time\nif os.fork() == 0:\n    time.sleep(60)")
    assert orphan.status == 0 and orphan.leftovers
    with pytest.raises(AssertionError, match="still running"):
        check(orphan)
    # memory: what a child touches shows in its peak RSS, with room below the limit; what it
    # maps beyond the address-space limit fails
    idle = run("pass")
    assert idle.max_rss < GIB / 2
    grown = run("b = bytearray(300 << 20)")
    assert grown.max_rss - idle.max_rss > 290 << 20
    too_much = run("b = bytearray(256 << 20)", space=zygote.info["vm"] + (128 << 20))
    assert too_much.status == 1 and "MemoryError" in too_much.stderr


# ------------------------------------------------------------------------------------------
# special files, links and outputs onto inputs (made at run time: they cannot be committed)

def test_special_files_as_inputs(tmp_path, gam):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    for target in (fifo, "/dev/zero", loop, tmp_path / ("x" * 300 + ".toml")):
        zero = tmp_path / "zero.toml"
        zero.unlink(missing_ok=True)
        if target == "/dev/zero":
            zero.symlink_to("/dev/zero")
            target = zero
        err = check(gam("gws", target, cwd=tmp_path), (2,))
        assert "no such file" not in err or target == tmp_path / ("x" * 300 + ".toml")
    err = check(gam("gws", loop, cwd=tmp_path), (2,))
    assert "symbolic link loop" in err


@pytest.mark.slow
def test_design_never_writes_over_its_inputs(tmp_path, gam):
    space = tmp_path / "s.toml"
    space.write_text(TINY.read_text())
    link = tmp_path / "s.parquet"
    link.symlink_to(space)
    hard = tmp_path / "h.parquet"
    os.link(space, hard)
    before = _snapshot([space])
    for out in (link, hard):
        err = check(gam("design", "sweep", space, "--n", "4", "--out", out, cwd=tmp_path),
                    (2,))
        assert "destroy" in err
    err = check(gam("design", "optimize", space, "--out", "a.parquet", "--best-grasp",
                        "a.parquet", cwd=tmp_path), (2,))
    assert _snapshot([space]) == before


# ------------------------------------------------------------------------------------------
# ledger parts

HEADER = "id,section,quantity,unit,thesis_value,computed_value,tolerance,status,note,source"
GOOD = "a,T 3.2,x,N,1,1,0.01,reproduced,,01_x"
PARTS = {
    "empty": b"",
    "binary": bytes(range(256)) * 4,
    "latin1": (HEADER + "\n" + GOOD.replace("x,N", "caf\u00e9,N") + "\n").encode("latin-1"),
    "unbalanced_quote": f'{HEADER}\n"a,T,x,N,1,1,0.01,reproduced,,01_x\n'.encode(),
    "missing_column": f"{HEADER.rsplit(',', 1)[0]}\n{GOOD.rsplit(',', 1)[0]}\n".encode(),
    "extra_fields": f"{HEADER}\n{GOOD},q,u\n".encode(),
    "unknown_status": f"{HEADER}\n{GOOD.replace('reproduced', 'great')}\n".encode(),
    "non_numeric": f"{HEADER}\n{GOOD.replace(',1,1,', ',one,1,')}\n".encode(),
    "duplicate_ids": f"{HEADER}\n{GOOD}\n{GOOD}\n".encode(),
    "huge_number": f"{HEADER}\n{GOOD.replace(',1,1,', ',1e999,1,')}\n".encode(),
    "nul_byte": f"{HEADER}\n{GOOD}\n".encode().replace(b"T 3.2", b"T\x003.2"),
}


@pytest.mark.parametrize("name", [pytest.param(n, marks=[] if n == "extra_fields" else
                                               [pytest.mark.slow]) for n in PARTS])
def test_ledger_bad_part(name, tmp_path, gam):
    (tmp_path / "ledger").mkdir()
    (tmp_path / "ledger" / "p.csv").write_bytes(PARTS[name])
    err = check(gam("ledger", "collate", tmp_path, cwd=tmp_path), (2,))
    assert "p.csv" in err
    assert not (tmp_path / "ledger.csv").exists()


@pytest.mark.slow
def test_ledger_special_parts(tmp_path, gam):
    (tmp_path / "ledger").mkdir()
    loop = tmp_path / "ledger" / "loop.csv"
    loop.symlink_to(loop)
    assert "symbolic link loop" in check(gam("ledger", "collate", tmp_path, cwd=tmp_path),
                                         (2,))
    loop.unlink()
    (tmp_path / "ledger" / "zero.csv").symlink_to("/dev/zero")
    assert "device" in check(gam("ledger", "collate", tmp_path, cwd=tmp_path), (2,))
    (tmp_path / "ledger" / "zero.csv").unlink()
    (tmp_path / "ledger" / "out.csv").symlink_to(tmp_path / "ledger.csv")
    (tmp_path / "ledger.csv").write_text(f"{HEADER}\n{GOOD}\n")
    assert "destroy" in check(gam("ledger", "collate", tmp_path, cwd=tmp_path), (2,))


def test_ledger_text_is_made_inert(tmp_path, gam):
    (tmp_path / "ledger").mkdir()
    note = '=HYPERLINK("http://evil","x") <script>alert(1)</script>'
    (tmp_path / "ledger" / "p.csv").write_text(
        f'{HEADER}\na,T,x,N,1,2,0.01,differs-explained,"{note.replace(chr(34), chr(34) * 2)}",'
        f"01_x\n")
    check(gam("ledger", "collate", tmp_path, cwd=tmp_path), (0,))
    csv_text = (tmp_path / "ledger.csv").read_text()
    assert ",'=HYPERLINK" in csv_text.replace('"', "")
    md = (tmp_path / "ledger.md").read_text()
    assert "<script>" not in md and "&lt;script&gt;" in md


# ------------------------------------------------------------------------------------------
# hypothesis: mutated shipped files through the same loaders, in-process

_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([0, -0.0, 1e-320, 5e-324, 1e308, -1e308, 2**63, 2**64, 10**400]))


def _toml_number(x) -> str:
    if isinstance(x, float):
        if x != x:
            return "nan"
        if x in (float("inf"), float("-inf")):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    return str(x)


def _in_process(argv, capsys):
    """``gam argv`` in this process with a 10 s alarm: exit status and stderr."""
    def timeout(*_):
        raise AssertionError(f"gam {' '.join(map(str, argv))} took more than 10 s")

    old = signal.signal(signal.SIGALRM, timeout)
    signal.alarm(10)
    try:
        rc = cli.main([str(a) for a in argv])
    except SystemExit as exc:
        rc = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    return rc, capsys.readouterr().err


_GRASP_KEYS = ["mu = 0.3\nn_rays", "n_rays = 8", "force_bound_N = 0.75", "tilt_deg = -12.0",
               "size_mm = [5.0, 5.0]", "thickness_mm = 0.5", "rim_mm = 0.5", "gap_mm = 0.5",
               "outer_size_mm = [5.9, 5.9]", "stopper_clearance_mm = 0.05",
               "position_mm = [2.2, 2.2, 0.25]"]


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(key=st.sampled_from(_GRASP_KEYS), x=_NUMBERS)
def test_mutated_grasp_files_end_cleanly(key, x, tmp_path, capsys):
    text = FOUR.read_text()
    name, _, rest = key.partition(" = ")
    if rest.startswith("["):
        n = rest.count(",") + 1
        new = f"{name} = [{', '.join([_toml_number(x)] * n)}]"
    else:
        new = f"{name} = {_toml_number(x)}" + ("\nn_rays" if key.endswith("n_rays") else "")
    path = tmp_path / "g.toml"
    i = text.index("[chip]")
    path.write_text(text[:i] + text[i:].replace(key, new, 1))
    rc, err = _in_process(["gws", path, "--json"], capsys)
    assert rc in (0, 2) and "Traceback" not in err
    if rc:
        assert err.count("\n") == 1 and str(path) in err


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(cell=st.one_of(st.text(max_size=30), st.sampled_from(["1e308", "nan", "-inf", "\u0663",
                                                            "9" * 30, '"', "=1+1"])),
       column=st.integers(0, 4), row=st.integers(1, 30))
def test_mutated_placement_csvs_end_cleanly(cell, column, row, tmp_path, capsys):
    lines = PLACEMENT.read_text().splitlines()
    fields = lines[row].split(",")
    fields[column] = cell
    lines[row] = ",".join(fields)
    path = tmp_path / "p.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8", errors="surrogatepass")
    rc, err = _in_process(["trials", "placement", path, "--bootstrap", "0", "--json"], capsys)
    assert rc in (0, 2) and "Traceback" not in err
    if rc:
        assert err.count("\n") == 1 and str(path) in err


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(option=st.sampled_from(["--size", "--thickness", "--nu", "--mesh", "--q"]),
       value=st.one_of(st.floats(width=64).map(repr), st.integers(-(10**12), 10**12).map(str),
                       st.sampled_from(["nan", "inf", "-0", "1e-300", "٣"])))
def test_plate_arguments_end_cleanly(option, value, capsys):
    args = ["plate", "--method", "series"] if option != "--mesh" else ["plate"]
    argv = args + ([option, value, "5"] if option == "--size" else [f"{option}={value}"])
    rc, err = _in_process(argv, capsys)
    assert rc in (0, 2) and "Traceback" not in err
    if rc:
        assert err.count("\n") == 1
