"""A virtual pick-and-place machine that host software drives over a serial line or TCP.

``gam serve`` opens a pseudo-terminal (and optionally a loopback TCP port), and answers each
line a host sends as RepRap/Marlin firmware does, executing the program on the streaming
:class:`gam.emulator.runner.Emulator`. When the program ends (``M2``/``M30``), the host closes
the port or the time limit is reached, the emulation's report is the one ``gam emulate --json``
prints.

The host protocol (as Marlin implements it, and Printrun's ``printcore`` speaks it)
----------------------------------------------------------------------------------------
- On open the firmware sends ``start``.
- A line may carry a line number and a checksum: ``N<n> <command>*<c>``, where ``c`` is the
  XOR of the bytes before ``*``. A numbered line must be numbered one more than the last
  accepted one (``M110`` lines excepted) and must carry a checksum; a checksum needs a line
  number. A line that breaks a rule is not executed; the reply is
  ``Error:<reason>, Last Line: <last>``, ``Resend: <last + 1>``, ``ok``.
- Every accepted line is answered with ``ok`` (after any report lines); a blank line, as in
  Marlin, with nothing. A line that makes the
  emulator record a finding is answered with ``echo:line <n>: <severity> [<code>] <message>``
  first (hosts log ``echo:`` lines).
- ``M110 [N<n>]`` sets the last line number (``M110 N-1``: the next line is ``N0``).
- ``M105``: ``ok T:25.0 /0.0 B:25.0 /0.0`` (no heaters; the temperature line hosts wait for).
- ``M114``: ``X:… Y:… Z:… E:0.00 Count X:… Y:… Z:…`` (mm, machine coordinates) and ``ok``.
- ``M115``: a firmware line naming gam and the machine profile, and ``ok``.
- ``M400`` waits until the emulated motion is done (with ``time_scale`` > 0, until the wall
  clock has caught up with the emulated time), then ``ok``.

Program line numbers
--------------------
The emulator's findings name *program lines*: a numbered line ``N<n>`` is program line
``n − m``, where ``m`` is the number the last ``M110`` set (0 before any); an unnumbered line
is one more than the line before. A host that numbers from ``M110 N-1`` (printcore) thus
numbers its lines 1, 2, … in the order it sends them. Hosts send neither blank nor comment-only
lines, so these are the lines of the program with those removed. ``M105``, ``M110``, ``M114``
and ``M115`` are host-protocol queries: they are answered, not emulated, and take no program
line.
"""

from __future__ import annotations

import os
import re
import select
import socket
import time
import tty
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..facts import MM

TEMPERATURE_REPLY = "ok T:25.0 /0.0 B:25.0 /0.0"
#: The reply to a second host while one is connected.
BUSY = "Error:busy: another host is connected"
#: Host-protocol commands answered by the firmware layer, never emulated (no program line).
QUERIES = frozenset({"M105", "M110", "M114", "M115"})
#: Longest line accepted, bytes (Marlin's buffer is 96; generous, but bounded).
MAX_LINE = 4096
#: Seconds the server keeps answering after the program's end (M2/M30) for the host to read.
LINGER = 2.0
#: Reply bytes held for a host that does not read, before input is no longer read.
MAX_PENDING = 1 << 20

# ASCII digits only ([0-9], not \d): a superscript or Arabic-Indic digit is not a number here,
# as in the G-code tokenizer; at most 18 digits, so every number fits an int64
_NUMBER = re.compile(r"[ \t]*[Nn][ \t]*([-+]?[0-9]{1,18})(?![0-9])")
_COMMAND = re.compile(r"[ \t]*([GMTgmt])[ \t]*0*([0-9]{1,9})(?![0-9.])")
_M110_N = re.compile(r"[Nn][ \t]*([-+]?[0-9]{1,18})(?![0-9])")
_CHECKSUM = re.compile(r"[0-9]{1,3}")


def checksum(text: str) -> int:
    """RepRap checksum: the XOR of the bytes of ``text`` (the line before ``*``)."""
    c = 0
    for b in text.encode("utf-8", "surrogateescape"):
        c ^= b
    return c


@dataclass(frozen=True)
class Frame:
    """One received line split into its parts.

    Attributes
    ----------
    number : the ``N`` line number, or None.
    body : the command text without the line number and checksum.
    given : the checksum after ``*`` (None without ``*``; -1 when not a number 0–255).
    computed : the checksum of the text before ``*`` (None without ``*``).
    """

    number: int | None
    body: str
    given: int | None
    computed: int | None


def split_frame(line: str) -> Frame:
    """Split ``N<n> <command>*<c>`` into number, body and checksums (no verification)."""
    text = line.rstrip("\r\n")
    given = computed = None
    star = text.rfind("*")
    if star >= 0:
        tail = text[star + 1:].strip()
        given = int(tail) if _CHECKSUM.fullmatch(tail) and int(tail) < 256 else -1
        computed = checksum(text[:star])
        text = text[:star]
    m = _NUMBER.match(text)
    number = None
    if m:
        number = int(m.group(1))
        text = text[m.end():]
    return Frame(number, text.strip(), given, computed)


def command_of(body: str) -> str | None:
    """The first command word of ``body`` normalised (``m0105`` → ``M105``), or None."""
    m = _COMMAND.match(body)
    return f"{m.group(1).upper()}{int(m.group(2))}" if m else None


class HostProtocol:
    """Line numbers, checksums and resend requests of the RepRap host protocol (Marlin's rules).

    :meth:`accept` takes one received line and returns ``(body, program_line, replies)``:
    the command and its program line number (None for the :data:`QUERIES`), or
    ``(None, None, replies)`` when the line is refused (``replies`` then hold the error, the
    resend request and ``ok``) or empty.
    """

    def __init__(self):
        self.last_n = 0          # last accepted line number
        self.base = 0            # number set by the last M110: program line = N − base
        self.program_line = 0    # program line of the last accepted program line

    def _refuse(self, reason: str):
        return None, None, [f"Error:{reason}, Last Line: {self.last_n}",
                            f"Resend: {self.last_n + 1}", "ok"]

    def accept(self, line: str):
        """Handle one line from the host (RepRap host protocol: line numbers, checksums, resends); returns
        the reply lines."""
        f = split_frame(line)
        if not f.body and f.number is None and f.given is None:
            return None, None, []
        is_m110 = command_of(f.body) == "M110"
        if f.number is None:
            if f.given is not None:
                return self._refuse("No Line Number with checksum")
        else:
            if f.number != self.last_n + 1 and not is_m110:
                return self._refuse("Line Number is not Last Line Number+1")
            if f.given is None:
                return self._refuse("No Checksum with line number")
            if f.given != f.computed:
                return self._refuse("checksum mismatch")
            self.last_n = f.number
        cmd = command_of(f.body)
        if cmd == "M110":
            m = _M110_N.search(f.body[4:])
            n = int(m.group(1)) if m else (f.number if f.number is not None else 0)
            self.last_n = self.base = n
            self.program_line = 0
            return f.body, None, []
        if cmd in QUERIES:
            return f.body, None, []
        self.program_line = (f.number - self.base if f.number is not None
                             else self.program_line + 1)
        return f.body, self.program_line, []


def position_reply(position) -> str:
    """The ``M114`` report line for a machine position (m, (3,))."""
    x, y, z = (float(v) / MM for v in position)
    return f"X:{x:.2f} Y:{y:.2f} Z:{z:.2f} E:0.00 Count X:{x:.2f} Y:{y:.2f} Z:{z:.2f}"


class Session:
    """Host protocol plus the emulator: :meth:`handle` turns one line into reply lines.

    Parameters
    ----------
    emulator : a streaming :class:`gam.emulator.runner.Emulator` (``feed_line``, ``position``,
        ``time_s``, ``done``).
    machine : machine profile name, for ``M115``.
    time_scale : wall seconds per emulated second that ``M400`` waits for (0: no waiting).
    clock, sleep : time source and sleep (injectable for tests).
    """

    def __init__(self, emulator, machine: str = "", time_scale: float = 0.0,
                 clock=time.monotonic, sleep=time.sleep):
        self.protocol = HostProtocol()
        self.emulator = emulator
        self.machine = machine
        self.time_scale = time_scale
        self.clock, self.sleep = clock, sleep
        self.t0 = clock()
        self.n_lines = 0
        self._seen = 0

    @property
    def done(self) -> bool:
        """Whether the program has ended (M2/M30)."""
        return bool(self.emulator.done)

    def _query(self, cmd: str) -> list | None:
        if cmd == "M105":
            return [TEMPERATURE_REPLY]
        if cmd == "M114":
            return [position_reply(self.emulator.position), "ok"]
        if cmd == "M115":
            return [f"FIRMWARE_NAME:gam serve (emulated) MACHINE_TYPE:{self.machine} "
                    "PROTOCOL_VERSION:1.0 EXTRUDER_COUNT:0", "ok"]
        if cmd == "M110":
            return ["ok"]
        return None

    def wait_for_motion(self, deadline: float = float("inf")) -> None:
        """Sleep until the wall clock reaches the emulated time × ``time_scale`` (M400)."""
        if self.time_scale > 0:
            until = min(self.t0 + self.emulator.time_s * self.time_scale, deadline)
            while (left := until - self.clock()) > 0:
                self.sleep(min(left, 0.1))

    def handle(self, line: str, deadline: float = float("inf")) -> list:
        """Reply lines for one received line (without line ends)."""
        body, program_line, replies = self.protocol.accept(line)
        if body is None:
            return replies
        if self.done:       # after M2/M30 the machine no longer executes anything
            return ["ok"]
        reply = self._query(command_of(body) or "")
        if reply is not None:
            return reply
        self.n_lines += 1
        self.emulator.feed_line(body, program_line)
        if command_of(body) == "M400":
            self.wait_for_motion(deadline)
        return self._echo_findings() + ["ok"]

    def _echo_findings(self) -> list:
        """Findings the last line produced, as firmware ``echo:`` lines the host logs."""
        found = getattr(self.emulator, "findings", ())
        new, self._seen = found[self._seen:], len(found)
        return [f"echo:line {f.line}: {f.severity} [{f.code}] {' '.join(f.message.split())}"
                for f in new]


# --------------------------------------------------------------------------------------------
# transport: a pseudo-terminal and a loopback TCP port

class Channel:
    """One byte stream to a host (a pty master or a TCP connection): line framing in,
    buffered non-blocking writes out. ``closed`` once the host has gone."""

    def __init__(self, fd: int, name: str, is_pty: bool = False):
        self.fd, self.name, self.is_pty = fd, name, is_pty
        os.set_blocking(fd, False)
        self.inbuf = b""
        self.outbuf = b""
        self.connected = False
        self.closed = False
        self.discarding = False
        self.received = 0
        self.owner = False

    def close(self) -> None:
        """Send what is pending and close the link."""
        self.flush()
        try:
            os.close(self.fd)
        except OSError:
            pass
        self.closed = True

    def send(self, lines) -> None:
        """Queue reply lines for the host (sent by :meth:`flush`)."""
        if lines:
            self.outbuf += "".join(f"{s}\n" for s in lines).encode("utf-8")

    def flush(self) -> None:
        """Write queued replies as far as the link takes them without blocking."""
        while self.outbuf and not self.closed:
            try:
                n = os.write(self.fd, self.outbuf)
            except BlockingIOError:
                return
            except OSError:
                self.closed = True
                return
            self.outbuf = self.outbuf[n:]

    def lines(self, data: bytes) -> list:
        r"""Complete lines in ``data`` plus what was buffered (``\n`` or ``\r`` ends a line;
        an overlong line becomes the marker None)."""
        buf = self.inbuf + data
        parts = re.split(rb"[\r\n]", buf)
        self.inbuf = parts.pop()
        out = []
        for p in parts:
            if self.discarding:
                self.discarding = False
                continue
            out.append(p.decode("utf-8", "replace") if len(p) <= MAX_LINE else None)
        if len(self.inbuf) > MAX_LINE:
            # one refusal per over-long line, however many reads it spans
            if not self.discarding:
                out.append(None)
            self.inbuf, self.discarding = b"", True
        return out

    def read(self) -> list:
        """The complete lines the host has sent since the last call (non-blocking)."""
        try:
            data = os.read(self.fd, 65536)
        except BlockingIOError:
            return []
        except OSError:          # EIO: the pty's last slave has closed
            data = b""
        if not data:
            if not self.received:
                # opened and closed without a word (``stty -F`` before the real open, as
                # printcore does; a port probe): not the end of a session
                self.connected, self.inbuf, self.outbuf = False, b"", b""
                self.owner = False
                if not self.is_pty:          # a pty waits for its next open; a socket is gone
                    self.close()
            else:
                self.closed = True
            return []
        out = self.lines(data)
        self.received += len(out)
        return out


def open_pty(link: str | Path) -> tuple[Channel, str]:
    """A raw-mode pseudo-terminal whose slave ``link`` (a new symlink) points at.

    Returns the master channel and the slave's device path. The slave is closed here, so the
    master sees a hang-up until a host opens the link (how :func:`run` notices the host).
    """
    link = Path(link)
    if link.is_symlink():
        if not os.readlink(link).startswith("/dev/pts/"):
            raise InputError("exists and is not a pseudo-terminal link of gam serve",
                             file=link, field="--link")
    elif link.exists():
        raise InputError("exists; give a path for a new symlink", file=link, field="--link")
    if not link.parent.is_dir():
        raise InputError("its directory does not exist", file=link, field="--link")
    master, slave = os.openpty()
    tty.setraw(slave)            # no echo, no line editing: bytes pass unchanged
    name = os.ttyname(slave)
    os.close(slave)
    tmp = link.with_name(f".{link.name}.{os.getpid()}")
    os.symlink(name, tmp)
    os.replace(tmp, link)
    return Channel(master, name, is_pty=True), name


def parse_tcp(text: str) -> tuple[str, int]:
    """``HOST:PORT`` with a loopback host (127.0.0.1, ::1 or localhost)."""
    host, sep, port = text.rpartition(":")
    host = host.strip("[]")
    if not sep or not re.fullmatch(r"[0-9]{1,5}", port) or not 0 <= int(port) <= 65535:
        raise InputError(f"{text[:80]!r} is not HOST:PORT (a port of ASCII digits, 0 … 65535)",
                         field="--tcp")
    if host not in ("127.0.0.1", "::1", "localhost"):
        raise InputError(f"{host!r}: the TCP listener binds to loopback only "
                         "(127.0.0.1, ::1, localhost)", field="--tcp")
    return host, int(port)


def open_tcp(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (loopback; port 0 takes any free port)."""
    fam = socket.AF_INET6 if host == "::1" else socket.AF_INET
    s = socket.socket(fam, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        s.bind((host, port))
    except OSError as e:
        s.close()
        raise InputError(f"cannot listen on {host}:{port}: {e.strerror}", field="--tcp") from None
    s.listen(1)
    s.setblocking(False)
    return s


def _poll_pty(ch: Channel) -> None:
    """Notice a host opening the pty: the master's hang-up clears; greet it with ``start``.
    (A host closing it is seen by :meth:`Channel.read`: EIO once what it wrote is read.)"""
    p = select.poll()
    p.register(ch.fd, select.POLLIN)
    if not any(ev & select.POLLHUP for _, ev in p.poll(0)):
        ch.connected = True
        ch.send(["start"])


def _may_drive(ch: Channel, channels: list) -> bool:
    """Whether ``ch``'s lines are executed: the first channel to send a line owns the machine
    while it stays connected (a pty host opened while a TCP host streams is refused, and the
    other way round)."""
    if not ch.owner and not any(c.owner and c.connected and not c.closed
                                for c in channels if c is not ch):
        ch.owner = True
    return ch.owner


def _step(session: Session, channels: list, listener, deadline: float) -> None:
    """One round of the event loop: accept, read, handle, write (waits at most 50 ms)."""
    for ch in channels:
        if ch.is_pty and not ch.connected:
            _poll_pty(ch)
    watch = {ch.fd: ch for ch in channels if ch.connected and not ch.closed}
    rlist = list(watch) + ([listener.fileno()] if listener is not None else [])
    wlist = [fd for fd, ch in watch.items() if ch.outbuf]
    r, w, _ = select.select(rlist, wlist, [], 0.05)
    if listener is not None and listener.fileno() in r:
        try:
            conn, _addr = listener.accept()
        except BlockingIOError:
            conn = None
        if conn is not None:
            ch = Channel(conn.detach(), "tcp")
            if any(c.connected and not c.closed for c in channels):
                # one machine, one host (as on a serial line): a second host, on the pty or
                # on TCP, would interleave its lines with the first one's
                ch.send([BUSY])
                ch.close()
            else:
                ch.connected = True
                ch.send(["start"])
                channels.append(ch)
    for fd in r:
        ch = watch.get(fd)
        if ch is None or len(ch.outbuf) > MAX_PENDING:
            continue
        lines = ch.read()
        if lines and not _may_drive(ch, channels):
            ch.send([BUSY])
            continue
        for line in lines:
            if line is None:
                ch.send([f"Error:line too long (over {MAX_LINE} bytes), Last Line: "
                         f"{session.protocol.last_n}", f"Resend: {session.protocol.last_n + 1}",
                         "ok"])
            else:
                ch.send(session.handle(line, deadline))
    for ch in channels:
        ch.flush()


def run(session: Session, channels: list, listener=None, max_seconds: float | None = None,
        clock=time.monotonic) -> str:
    """Serve until the program ends, a connected host closes, or ``max_seconds`` pass.

    Returns why it stopped: ``"program end"``, ``"host closed"`` or ``"time limit"``.
    """
    deadline = clock() + max_seconds if max_seconds is not None else float("inf")
    ended = None
    while True:
        if ended is None and session.done:
            # closing the pty at once would discard the replies the host has not read yet:
            # keep answering for a moment, or until the host closes
            ended = clock()
            deadline = min(deadline, ended + LINGER)
        if any(ch.connected and ch.closed for ch in channels):
            return "program end" if ended is not None else "host closed"
        if clock() >= deadline:
            return "program end" if ended is not None else "time limit"
        _step(session, channels, listener, deadline)
