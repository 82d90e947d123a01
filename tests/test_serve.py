"""``gam serve``: the host protocol (pure functions, against Printrun's own framing), the
session replies, and the real host client — Printrun's ``printcore`` — streaming Appendix A.3
over the pseudo-terminal and over TCP. Every wait is bounded; the server stops by itself
(``--max-seconds``)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import select
import subprocess
import sys
import threading
import time
from functools import reduce
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gam.cli import main
from gam.emulator import run_program
from gam.emulator.serve import (
    TEMPERATURE_REPLY,
    HostProtocol,
    Session,
    checksum,
    command_of,
    parse_tcp,
    position_reply,
    split_frame,
)
from gam.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
A3 = ROOT / "data" / "gcode" / "appendix_a3.gcode"
GAM = [sys.executable, "-m", "gam"]
#: Bounds on every wait, s: the CLI takes several seconds to import on a loaded machine.
STARTUP = 60
MAX_SECONDS = 90

printcore_mod = pytest.importorskip("printrun.printcore")
gcoder = pytest.importorskip("printrun.gcoder")


def host_line(n: int, command: str) -> str:
    """A line framed exactly as printcore frames it (its own _send code path)."""
    prefix = f"N{n} {command}"
    return f"{prefix}*{printcore_mod.printcore._checksum(None, prefix)}"


# --------------------------------------------------------------------------------------------
# protocol, pure

@settings(max_examples=200, derandomize=True)
@given(st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=60))
def test_checksum_equals_printcores(text):
    assert checksum(text) == reduce(lambda x, y: x ^ y, map(ord, text), 0)


@settings(max_examples=100, derandomize=True)
@given(n=st.integers(-1, 10 ** 6),
       cmd=st.text(alphabet="GMXYZ0123456789. -", min_size=1, max_size=30).map(str.strip)
       .filter(lambda s: s and "*" not in s))
def test_split_frame_inverts_printcores_framing(n, cmd):
    f = split_frame(host_line(n, cmd))
    assert (f.number, f.body) == (n, cmd) and f.given == f.computed


def test_command_of_normalises():
    assert command_of("m0105") == "M105" and command_of(" G1 X2") == "G1"
    assert command_of("M1100") == "M1100" and command_of("G1.5") is None
    assert command_of("") is None and command_of("X5") is None


def accept_all(proto, lines):
    return [proto.accept(s) for s in lines]


def test_printcore_stream_numbers_program_lines_from_one():
    p = HostProtocol()
    out = accept_all(p, [host_line(-1, "M110 N-1"), host_line(0, "G28"), host_line(1, "T6")])
    assert out == [("M110 N-1", None, []), ("G28", 1, []), ("T6", 2, [])]


def test_checksum_mismatch_asks_for_the_same_line_again():
    p = HostProtocol()
    p.accept(host_line(-1, "M110 N-1"))
    p.accept(host_line(0, "G28"))
    good = host_line(1, "G0 X5")
    bad = good[:-1] + str((int(good[-1]) + 1) % 10)
    assert p.accept(bad) == (None, None, ["Error:checksum mismatch, Last Line: 0",
                                          "Resend: 1", "ok"])
    assert p.accept(good) == ("G0 X5", 2, [])


@pytest.mark.parametrize("line, reason", [
    ("N5 G28*1", "Line Number is not Last Line Number+1"),     # skipped lines 1-4
    ("N1 G28", "No Checksum with line number"),
    ("G28*3", "No Line Number with checksum"),
    ("N1 G28*x", "checksum mismatch"),
])
def test_protocol_errors_request_a_resend(line, reason):
    p = HostProtocol()
    assert p.accept(line) == (None, None, [f"Error:{reason}, Last Line: 0", "Resend: 1", "ok"])


def test_m110_sets_the_line_number_and_unnumbered_lines_count_on():
    p = HostProtocol()
    assert p.accept(host_line(7, "M110 N40"))[1] is None
    assert p.accept(host_line(41, "G28")) == ("G28", 1, [])
    assert p.accept("G0 Z5") == ("G0 Z5", 2, [])
    assert p.accept("") == (None, None, [])
    assert p.accept(host_line(40, "G0 Z1"))[2][1] == "Resend: 42"


def test_parse_tcp_is_loopback_only():
    assert parse_tcp("127.0.0.1:8080") == ("127.0.0.1", 8080)
    for bad in ("0.0.0.0:80", "192.168.1.2:80", "127.0.0.1", "127.0.0.1:x", "localhost:70000"):
        with pytest.raises(InputError):
            parse_tcp(bad)


class FakeEmulator:
    """Records what it is fed; moves 10 mm in X and takes 2 s per line."""

    def __init__(self):
        self.fed, self.time_s, self.done = [], 0.0, False
        self.position = np.zeros(3)

    def feed_line(self, text, line_no):
        self.fed.append((line_no, text))
        self.time_s += 2.0
        self.position = self.position + [10e-3, 0.0, 0.0]
        self.done = text.strip() in ("M2", "M30")


def test_session_answers_queries_without_emulating_them():
    fake = FakeEmulator()
    s = Session(fake, machine="hyrel")
    assert s.handle(host_line(-1, "M110 N-1")) == ["ok"]
    assert s.handle("M105") == [TEMPERATURE_REPLY]
    assert s.handle(host_line(0, "G0 X10")) == ["ok"]
    assert s.handle("M114") == [position_reply([10e-3, 0, 0]), "ok"]
    assert position_reply([10e-3, 0.25, 1e-3]).startswith("X:10.00 Y:250.00 Z:1.00 E:0.00")
    assert s.handle("M115")[0].startswith("FIRMWARE_NAME:gam serve")
    assert fake.fed == [(1, "G0 X10")]


def test_m400_waits_for_the_emulated_time_scaled():
    now = [100.0]
    slept = []

    def sleep(dt):
        slept.append(dt)
        now[0] += dt

    fake = FakeEmulator()
    s = Session(fake, time_scale=0.5, clock=lambda: now[0], sleep=sleep)
    s.handle("G0 X1")            # emulated 2 s
    s.handle("M400")             # emulated 4 s → wall 2 s after start
    assert now[0] == pytest.approx(102.0) and max(slept) <= 0.1 + 1e-12


def test_findings_are_echoed_before_ok():
    class Finding:
        line, severity, code, message = 2, "error", "pick-no-chip", "no chip\nhere"

    fake = FakeEmulator()
    fake.findings = []
    s = Session(fake)
    assert s.handle("G28") == ["ok"]
    fake.findings.append(Finding())
    assert s.handle("G4 P500") == ["echo:line 2: error [pick-no-chip] no chip here", "ok"]
    assert s.handle("G0 Z2") == ["ok"]


def test_after_program_end_lines_are_acknowledged_not_run():
    fake = FakeEmulator()
    s = Session(fake)
    s.handle("M2")
    assert s.done and s.handle("G0 X5") == ["ok"] and fake.fed == [(1, "M2")]


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.lists(st.binary(max_size=80), max_size=12))
def test_garbage_never_breaks_a_session(chunks):
    # bytes as a host might send them, split anywhere: every line gets replies, nothing raises,
    # an overlong line becomes one error, and the report can still be made
    from gam.emulator import load_profile, load_workspace
    from gam.emulator.runner import Emulator
    from gam.emulator.serve import MAX_LINE, Channel

    prof = ROOT / "data" / "machines" / "hyrel.toml"
    s = Session(Emulator(load_profile(prof), load_workspace(prof), record_moves=False))
    r, w = os.pipe()
    try:
        ch = Channel(r, "test")
        for c in chunks + [b"x" * (MAX_LINE + 5), b"\nG28\n"]:
            for line in ch.lines(c):
                replies = ["Error:long"] if line is None else s.handle(line)
                if line is not None and not line.strip():
                    assert replies == []          # as Marlin: a blank line gets no reply
                else:
                    assert replies and replies[-1].startswith(("ok", "Error"))
    finally:
        os.close(r)
        os.close(w)
    assert set(s.emulator.finish().summary()) >= {"picks", "errors"}


# --------------------------------------------------------------------------------------------
# the real server and the real host client

def wait_for(pred, timeout: float, what: str):
    t = time.monotonic()
    while not pred():
        if time.monotonic() - t > timeout:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.02)


def start_server(tmp_path, *args, max_seconds=MAX_SECONDS):
    report = tmp_path / "report.json"
    proc = subprocess.Popen(GAM + ["serve", *args, "--report", str(report),
                                   "--max-seconds", str(max_seconds)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, report


def serve_in_process(tmp_path, args, client, max_seconds=30):
    """Run ``gam serve`` in this process (main thread: it installs a SIGTERM handler) while
    ``client(printed)`` runs in a thread (``printed()``: the server's stdout so far); returns
    (exit status, report dict or None, stdout)."""
    report = tmp_path / "report.json"
    failure = []

    out = io.StringIO()

    def run_client():
        try:
            client(out.getvalue)
        except BaseException as e:        # re-raised in the test below
            failure.append(e)

    t = threading.Thread(target=run_client, daemon=True)
    t.start()
    with contextlib.redirect_stdout(out):
        rc = main(["serve", *args, "--report", str(report), "--max-seconds", str(max_seconds)])
    t.join(timeout=STARTUP)
    if failure:
        raise failure[0]
    return rc, json.loads(report.read_text()) if report.exists() else None, out.getvalue()


def finish(proc, timeout=MAX_SECONDS + 10):
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    return proc.returncode, out, err


def read_line(proc, timeout=None) -> str:
    timeout = STARTUP if timeout is None else timeout
    r, _, _ = select.select([proc.stdout], [], [], timeout)
    assert r, "server printed nothing"
    return proc.stdout.readline()


def sent_program(path: Path) -> list:
    """The lines printcore sends for a file: comments stripped, empty lines skipped."""
    lines = [gcoder.gcode_strip_comment_exp.sub("", s).strip()
             for s in path.read_text().splitlines()]
    return [s for s in lines if s]


def expected_report(path: Path) -> dict:
    return run_program("\n".join(sent_program(path))).summary()


def stream(port: str, path: Path):
    p = printcore_mod.printcore(port, 115200)
    try:
        wait_for(lambda: p.online, STARTUP, "the host to come online")
        p.startprint(gcoder.LightGCode(path.read_text().splitlines()))
        wait_for(lambda: not p.printing, STARTUP, "the print to finish")
        time.sleep(0.2)           # the trailing M110 N-1 printcore sends after the last line
    finally:
        p.disconnect()


@pytest.mark.slow
def test_printcore_streams_a3_over_the_pty_and_the_report_is_gam_emulates(tmp_path):
    link = tmp_path / "hyrel"
    proc, report = start_server(tmp_path, "--link", str(link))
    try:
        wait_for(link.is_symlink, STARTUP, "the link")
        stream(str(link), A3)
    finally:
        rc, out, err = finish(proc)
    got = json.loads(report.read_text())
    assert got == expected_report(A3)
    # the same as the file's report once the file's lines are numbered as the host sent them
    file_report = run_program(A3).summary()
    kept = [i + 1 for i, s in enumerate(A3.read_text().splitlines())
            if gcoder.gcode_strip_comment_exp.sub("", s).strip()]
    assert {k: got[k] for k in ("picks", "places", "cycle_time_s")} == \
        {k: file_report[k] for k in ("picks", "places", "cycle_time_s")}
    assert [(kept[f["line"] - 1], f["code"]) for f in got["errors"]] == \
        [(f["line"], f["code"]) for f in file_report["errors"]]
    assert rc == 2 and "offset-unset" in err and not link.exists()
    assert "host closed" in out


@pytest.mark.slow
def test_tcp_listener_serves_printcore_too(tmp_path):
    def client(printed):
        wait_for(lambda: "listening on" in printed(), STARTUP, "the listener")
        port = printed().split("listening on ", 1)[1].split()[0]
        stream(port, A3)

    rc, got, out = serve_in_process(tmp_path, ["--tcp", "127.0.0.1:0"], client)
    assert got == expected_report(A3) and rc == 2


def test_tcp_serves_one_host_at_a_time(tmp_path):
    import socket
    seen = []

    def client(printed):
        wait_for(lambda: "listening on" in printed(), STARTUP, "the listener")
        host, port = printed().split("listening on ", 1)[1].split()[0].split(":")
        with socket.create_connection((host, int(port)), timeout=STARTUP) as a:
            seen.append(a.makefile().readline().strip())
            with socket.create_connection((host, int(port)), timeout=STARTUP) as b:
                seen.append(b.makefile().readline().strip())
            a.sendall(b"G28\nM2\n")
            f = a.makefile()
            seen.extend([f.readline().strip(), f.readline().strip()])

    rc, got, out = serve_in_process(tmp_path, ["--tcp", "127.0.0.1:0"], client)
    assert seen == ["start", "Error:busy: another host is connected", "ok", "ok"]
    assert rc == 0 and "program end" in out


def raw_exchange(fd, data: bytes, n_lines: int, timeout=20.0) -> list:
    os.write(fd, data)
    buf, t = b"", time.monotonic()
    while buf.count(b"\n") < n_lines and time.monotonic() - t < timeout:
        r, _, _ = select.select([fd], [], [], 0.1)
        if r:
            buf += os.read(fd, 4096)
    return buf.decode().splitlines()


def test_corrupted_checksum_gets_error_and_resend_over_the_pty(tmp_path):
    link = tmp_path / "hyrel"
    seen = []

    def client(printed):
        wait_for(link.is_symlink, STARTUP, "the link")
        fd = os.open(link, os.O_RDWR | os.O_NOCTTY)
        try:
            seen.append(raw_exchange(fd, b"", 1))
            seen.append(raw_exchange(fd, (host_line(-1, "M110 N-1") + "\n").encode(), 1))
            good = host_line(0, "G28")
            bad = good.rsplit("*", 1)[0] + f"*{(checksum('N0 G28') + 1) % 256}"
            seen.append(raw_exchange(fd, (bad + "\n").encode(), 3))
            seen.append(raw_exchange(fd, (good + "\n").encode(), 1))
            seen.append(raw_exchange(fd, b"M114\n", 2))
            seen.append(raw_exchange(fd, b"M105\n", 1))
            seen.append(raw_exchange(fd, (host_line(1, "M2") + "\n").encode(), 1))
        finally:
            os.close(fd)

    rc, got, out = serve_in_process(tmp_path, ["--link", str(link)], client)
    assert seen[:4] == [["start"], ["ok"],
                        ["Error:checksum mismatch, Last Line: -1", "Resend: 0", "ok"], ["ok"]]
    assert seen[4][0].startswith("X:0.00 Y:0.00 Z:0.00") and seen[4][1] == "ok"
    assert seen[5:] == [[TEMPERATURE_REPLY], ["ok"]]
    assert rc == 0 and "program end" in out and got["errors"] == [] and not link.exists()


@pytest.mark.slow
def test_no_host_stops_at_max_seconds_with_a_report(tmp_path):
    link = tmp_path / "hyrel"
    t = time.monotonic()
    rc, got, out = serve_in_process(tmp_path, ["--link", str(link)], lambda printed: None,
                                   max_seconds=1)
    assert rc == 0 and "time limit" in out and time.monotonic() - t < STARTUP
    assert got["picks"] == 0 and not link.exists()


@pytest.mark.parametrize("args, what", [
    (["--tcp", "0.0.0.0:5555"], "--tcp"),
    ([], "--link"),
    (["--link", "{tmp}/file"], "--link"),
    (["--link", "{tmp}/no/such/dir/link"], "--link"),
    (["--link", "{tmp}/l", "--max-seconds", "nan"], "--max-seconds"),
    (["--link", "{tmp}/l", "--report", "{tmp}"], "--report"),
    (["--link", "{tmp}/l", "--wafer", "250,nan"], "--wafer"),
    (["--link", "{tmp}/l", "--gripper", "no_such_design"], "--gripper"),
])
def test_bad_arguments_exit_2_with_one_line(tmp_path, capsys, args, what):
    (tmp_path / "file").write_text("x")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    extra = [] if "--max-seconds" in args else ["--max-seconds", "2"]
    rc = main(["serve", *args, *extra])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and what in err
    assert (tmp_path / "file").read_text() == "x" and not (tmp_path / "l").exists()


# --------------------------------------------------------------------------------------------
# a misbehaving host

@pytest.mark.parametrize("line", ["N1 G28*\u00b2", "N1 G28*\u0661\u0662", "N\u00b9 G28*12",
                                  "N1 G28*" + "9" * 5000, "N" + "9" * 5000 + " G28*1"])
def test_non_ascii_or_huge_numbers_in_a_frame_are_refused_not_raised(line):
    body, program_line, replies = HostProtocol().accept(line)
    assert body is None and replies[0].startswith("Error:") and replies[-1] == "ok"


def test_unicode_digits_are_no_command_numbers():
    assert command_of("M\u0661\u0660\u0665") is None and command_of("M105") == "M105"


@pytest.mark.parametrize("text", ["127.0.0.1:\u0668\u0662\u0665\u0660", "127.0.0.1:\uff18",
                                  "127.0.0.1:8\u00b2", "127.0.0.1:" + "1" * 400])
def test_tcp_ports_take_ascii_digits_only(text):
    with pytest.raises(InputError, match="--tcp"):
        parse_tcp(text)


@pytest.mark.parametrize("args", [["--max-seconds", "1e308"], ["--max-seconds", "604801"],
                                  ["--time-scale", "1e300"], ["--max-seconds", "\u0661"]])
def test_time_options_are_bounded(tmp_path, capsys, args):
    extra = [] if "--max-seconds" in args else ["--max-seconds", "2"]
    t = time.monotonic()
    assert main(["serve", "--link", str(tmp_path / "l"), *args, *extra]) == 2
    assert time.monotonic() - t < STARTUP and args[0] in capsys.readouterr().err


def test_a_misbehaving_tcp_host_gets_protocol_replies_and_the_server_survives(tmp_path):
    import tracemalloc
    import socket
    seen = {}

    def client(printed):
        wait_for(lambda: "listening on" in printed(), STARTUP, "the listener")
        host, port = printed().split("listening on ", 1)[1].split()[0].split(":")
        with socket.create_connection((host, int(port)), timeout=STARTUP) as a:
            f = a.makefile("rb")
            assert f.readline() == b"start\n"

            def ask(data: bytes, n: int) -> list:
                a.sendall(data)
                return [f.readline().decode().strip() for _ in range(n)]

            junk = bytes(range(256)).replace(b"\n", b"").replace(b"\r", b"")
            seen["garbage"] = ask(junk.replace(b"*", b"") + b"\n", 2)
            seen["garbage*"] = ask(junk + b"\n", 3)
            a.sendall(b"G0 X1 " * (10 * 1024 * 1024 // 6))       # 10 MB, no newline yet
            seen["long"] = ask(b"\n", 3)
            seen["bad checksum"] = ask(b"N1 G28*0\n", 3)
            seen["storm"] = [ask(b"N5 G28*0\n", 3)[1] for _ in range(200)]
            good = host_line(1, "G28")
            seen["good"] = ask(f"{good}\n".encode(), 1)
            seen["end"] = ask((host_line(2, "M2") + "\n").encode(), 1)
            seen["after"] = ask(b"G0 X10\nM114\n", 2)
            a.sendall(b"G0 X2")                     # vanishes in the middle of a line

    # The server's own allocations, not the test process's lifetime peak (which earlier
    # in-process tests set): a server that kept the 10 MB line or the storm would show here.
    tracemalloc.start()
    try:
        rc, got, out = serve_in_process(tmp_path, ["--tcp", "127.0.0.1:0"], client,
                                        max_seconds=60)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert seen["garbage"][0].startswith("echo:line 1: error [malformed]")
    assert seen["garbage"][1] == "ok"
    assert seen["garbage*"] == ["Error:No Line Number with checksum, Last Line: 0", "Resend: 1",
                                "ok"]
    assert seen["long"] == ["Error:line too long (over 4096 bytes), Last Line: 0", "Resend: 1",
                            "ok"]
    assert seen["bad checksum"] == ["Error:checksum mismatch, Last Line: 0", "Resend: 1", "ok"]
    assert set(seen["storm"]) == {"Resend: 1"}
    assert seen["good"] == ["ok"] and seen["end"] == ["ok"] and seen["after"] == ["ok", "ok"]
    assert rc == 2 and "program end" in out and got["error_count"] == 1
    # the client's own 10 MB line is traced too; a server that kept it would double the peak
    assert peak < 16 * 2 ** 20, f"{peak / 2 ** 20:.0f} MiB allocated at the peak"


def test_a_tcp_host_is_refused_while_a_pty_host_is_connected(tmp_path):
    import socket
    link, seen = tmp_path / "hyrel", []

    def client(printed):
        wait_for(lambda: "listening on" in printed() and link.is_symlink(), STARTUP, "both")
        host, port = printed().split("listening on ", 1)[1].split()[0].split(":")
        fd = os.open(link, os.O_RDWR | os.O_NOCTTY)
        try:
            seen.append(raw_exchange(fd, b"", 1))
            seen.append(raw_exchange(fd, b"G28\n", 1))
            with socket.create_connection((host, int(port)), timeout=STARTUP) as b:
                seen.append([b.makefile().readline().strip()])
            seen.append(raw_exchange(fd, b"M2\n", 1))
        finally:
            os.close(fd)

    rc, got, out = serve_in_process(tmp_path, ["--link", str(link), "--tcp", "127.0.0.1:0"],
                                   client)
    assert seen == [["start"], ["ok"], ["Error:busy: another host is connected"], ["ok"]]
    assert rc == 0 and "program end" in out
