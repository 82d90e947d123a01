"""One long-lived headless Chromium, driven over the DevTools protocol (CDP) through
``--remote-debugging-pipe``, that renders page after page the way ``chromium --headless
--virtual-time-budget=N --dump-dom --screenshot`` renders one (tests/test_book.py), or keeps one
page open for scripts and prints (book/build.py prints the book twice from one load).

Starting Chromium costs about a second even for a plain page, and the book test renders some
forty pages: one browser per render thread pays that once. Each page is rendered as Chromium's
own headless command handler (components/headless/command_handler/headless_command.js) does
it: a new target on about:blank, ``Page.navigate``, wait for the frame's ``load`` lifecycle
event, then ``Emulation.setVirtualTimePolicy`` (pauseIfNetworkFetchesPending, the budget,
maxVirtualTimeTaskStarvationCount 9999) until ``Emulation.virtualTimeBudgetExpired``, then
the doctype + ``document.documentElement.outerHTML`` and a PNG ``Page.captureScreenshot``.
Each page also gets a browser context of its own (``Target.createBrowserContext``), so no
page sees another's storage: before, every page had a fresh profile, and Sphinx' search keeps
the searched words in localStorage for the next page it opens.

The pipe: Chromium reads NUL-terminated JSON messages on file descriptor 3 and writes them on
4. No new dependency: os.pipe, subprocess and select.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import select
import signal
import subprocess
import tempfile
import time
from pathlib import Path

#: How long Browser.close may take before the process group is killed.
CLOSE_GRACE = 5.0
#: What of Chromium's stderr an error message quotes.
STDERR_TAIL = 1500
#: The doctype + DOM, as --dump-dom prints it (headless_command.js' dumpDOM).
DUMP_DOM = ("(document.doctype ? new XMLSerializer().serializeToString(document.doctype) + '\\n'"
            " : '') + document.documentElement.outerHTML")


class BrowserError(RuntimeError):
    """Chromium did not answer in time, answered with an error, or exited."""


class Chromium:
    """A headless Chromium on a DevTools pipe, in a fresh profile under ``workdir``; one
    thread at a time may use it. Started on first use and again after an error (a fresh
    profile each time); ``close`` ends its whole process group."""

    def __init__(self, exe: str, flags: list[str], workdir: Path,
                 window: tuple[int, int] = (1280, 1800)):
        self.exe, self.workdir, self.window = exe, Path(workdir), window
        self.flags = [*flags, f"--window-size={window[0]},{window[1]}"]
        self.proc: subprocess.Popen | None = None
        self.starts = 0
        self._to_browser = self._from_browser = -1
        self._buffer = bytearray()
        self._events: list[dict] = []
        self._next_id = 0
        self._stderr: Path | None = None
        self._stderr_mark = 0

    # -- process -------------------------------------------------------------------------

    def _start(self) -> None:
        self.workdir.mkdir(parents=True, exist_ok=True)
        profile = Path(tempfile.mkdtemp(prefix="profile-", dir=self.workdir))
        self._stderr = profile.with_suffix(".stderr")
        to_r, to_w = os.pipe()          # we write commands, Chromium reads them on fd 3
        from_r, from_w = os.pipe()      # Chromium writes answers on fd 4, we read them
        # The pipe ends reach fds 3 and 4 through stdin/stdout and a shell redirection, not a
        # preexec_fn dup2: preexec_fn is not safe in a process with threads (the render
        # threads start browsers), the shell's `exec` keeps the pid (the wrapper
        # /usr/bin/chromium is a shell script that execs too).
        cmd = ["/bin/sh", "-c", 'exec "$@" 3<&0 4>&1 </dev/null >&2', "sh", self.exe,
               *self.flags, f"--user-data-dir={profile}", "--remote-debugging-pipe",
               "about:blank"]
        # A session of its own, so close() can kill the whole group; should this process die
        # without closing it, Chromium quits on the pipe's end of file (measured: < 1 s).
        self._to_browser, self._from_browser = to_w, from_r    # close() closes them
        try:
            with open(self._stderr, "wb") as err:
                self.proc = subprocess.Popen(cmd, stdin=to_r, stdout=from_w, stderr=err,
                                             start_new_session=True, close_fds=True)
        finally:
            os.close(to_r)              # Chromium's ends: its copies are all it needs
            os.close(from_w)
        self._buffer.clear()
        self._events.clear()
        self.starts += 1

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def close(self, graceful: bool = True) -> None:
        """Browser.close (if ``graceful``), then SIGKILL to the process group whatever it did
        (renderers and the GPU process included), and the pipes closed; safe to call twice."""
        proc, self.proc = self.proc, None
        if proc is not None:
            self._end(proc, graceful)
        for fd in (self._to_browser, self._from_browser):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._to_browser = self._from_browser = -1

    def _end(self, proc: subprocess.Popen, graceful: bool) -> None:
        with contextlib.suppress(OSError, subprocess.TimeoutExpired):
            if graceful and proc.poll() is None:
                self._send("Browser.close", {}, None)
                proc.wait(CLOSE_GRACE)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(CLOSE_GRACE)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def stderr_tail(self) -> str:
        """The end of what Chromium wrote to stderr since the current page began."""
        with contextlib.suppress(OSError, AttributeError):
            text = self._stderr.read_bytes()[self._stderr_mark:]
            return text[-STDERR_TAIL:].decode(errors="replace")
        return ""

    # -- protocol ------------------------------------------------------------------------

    def _send(self, method: str, params: dict, session: str | None) -> int:
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        data = json.dumps(msg).encode() + b"\0"
        while data:
            data = data[os.write(self._to_browser, data):]
        return self._next_id

    def _read_message(self, deadline: float, awaited: str) -> dict:
        """The next message, waiting until ``deadline`` (time.monotonic) at most."""
        while (end := self._buffer.find(b"\0")) < 0:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError(f"no {awaited} from Chromium within the page's time")
            if not select.select([self._from_browser], [], [], left)[0]:
                continue
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise BrowserError(f"Chromium exited (status {self.proc and self.proc.poll()})")
            self._buffer += chunk
        msg = json.loads(self._buffer[:end])
        del self._buffer[:end + 1]
        return msg

    def call(self, method: str, params: dict | None = None, session: str | None = None,
             deadline: float = 0.0) -> dict:
        """The result of one command; the events read meanwhile are kept for ``event``."""
        mid = self._send(method, params or {}, session)
        while True:
            msg = self._read_message(deadline, f"answer to {method}")
            if msg.get("id") == mid:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self._events.append(msg)

    def event(self, method: str, session: str, deadline: float, match=lambda p: True) -> dict:
        """The params of the first ``method`` event of ``session`` that ``match`` accepts."""
        while True:
            for i, ev in enumerate(self._events):
                if (ev["method"] == method and ev.get("sessionId") == session
                        and match(ev.get("params", {}))):
                    del self._events[i]
                    return ev.get("params", {})
            msg = self._read_message(deadline, f"{method} event")
            if "method" in msg:
                self._events.append(msg)
            if msg.get("method") == "Inspector.targetCrashed":
                raise BrowserError("the page's renderer crashed")

    # -- one page ------------------------------------------------------------------------

    @contextlib.contextmanager
    def page(self, url: str, timeout: float, window: bool = False):
        """A :class:`Page` on ``url`` after its load event, in a browser context of its own
        that is disposed of after the block. Everything must be done within ``timeout``
        seconds; on a timeout or a failure the browser is closed (the next page starts a fresh
        one) and BrowserError carries the end of Chromium's stderr. ``window``: the page's
        viewport is the window's size (what a screenshot needs)."""
        deadline = time.monotonic() + timeout
        try:
            if self.running():
                self._stderr_mark = self._stderr.stat().st_size
            else:                       # a new browser: its start-up messages belong here
                self.close()
                self._start()
                self._stderr_mark = 0
            context, session = self._open(url, deadline, window)
            yield Page(self, session, deadline)
            # closes the page too; on an error the whole browser is closed instead
            self.call("Target.disposeBrowserContext", {"browserContextId": context},
                      deadline=deadline)
            self._events.clear()    # the page's leftover events (the next page has new ids)
        except (BrowserError, OSError, ValueError, KeyError) as e:
            self.close(graceful=False)      # a browser that failed a page is not trusted
            raise BrowserError(f"{e}; Chromium's stderr ends:\n{self.stderr_tail()}") from e

    def _open(self, url: str, deadline: float, window: bool) -> tuple[str, str]:
        """(browser context, session) of a new target that navigated to ``url`` and loaded."""
        context = self.call("Target.createBrowserContext", deadline=deadline)["browserContextId"]
        target = self.call("Target.createTarget", {"url": "about:blank",
                                                   "browserContextId": context},
                           deadline=deadline)["targetId"]
        s = self.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                      deadline=deadline)["sessionId"]
        self.call("Inspector.enable", session=s, deadline=deadline)     # targetCrashed
        if window:
            # The window's size as the page's viewport: a target of a new browser context
            # opens in a window of its own, whose toolbar takes 87 px off --window-size; with
            # the override the screenshots equal --screenshot's pixel for pixel (measured).
            self.call("Emulation.setDeviceMetricsOverride",
                      {"width": self.window[0], "height": self.window[1],
                       "deviceScaleFactor": 0, "mobile": False}, s, deadline)
        self.call("Page.enable", session=s, deadline=deadline)
        self.call("Page.setLifecycleEventsEnabled", {"enabled": True}, s, deadline)
        nav = self.call("Page.navigate", {"url": url}, s, deadline)
        if nav.get("errorText"):
            raise BrowserError(f"navigation to {url} failed: {nav['errorText']}")
        # the load of this navigation (loaderId), not about:blank's, replayed on enabling
        self.event("Page.lifecycleEvent", s, deadline,
                   lambda p: p.get("name") == "load" and p.get("loaderId") == nav.get("loaderId"))
        return context, s

    def render(self, url: str, budget_ms: int, timeout: float) -> tuple[str, bytes]:
        """(DOM as --dump-dom prints it, PNG screenshot) of ``url`` after it loaded and
        ``budget_ms`` of virtual time ran; BrowserError (and the browser closed, to be started
        afresh by the next call) if that took longer than ``timeout`` seconds or failed."""
        with self.page(url, timeout, window=True) as page:
            page.call("Emulation.setVirtualTimePolicy",
                      {"policy": "pauseIfNetworkFetchesPending", "budget": budget_ms,
                       "maxVirtualTimeTaskStarvationCount": 9999})
            page.wait("Emulation.virtualTimeBudgetExpired")
            dom = page.evaluate(DUMP_DOM)
            # With virtual time paused (as the budget leaves it) the screenshot of a page with
            # WebGL canvases never comes (notebook 02 waited out the timeout); running the
            # clock again lets the compositor draw the frame. The DOM is already taken.
            page.call("Emulation.setVirtualTimePolicy", {"policy": "advance"})
            png = base64.b64decode(page.call("Page.captureScreenshot", {"format": "png"})["data"])
        return dom, png


class Page:
    """One loaded page of a :class:`Chromium` (from ``Chromium.page``): its session's commands,
    all bound to the page's deadline."""

    def __init__(self, browser: Chromium, session: str, deadline: float):
        self.browser, self.session, self.deadline = browser, session, deadline

    def call(self, method: str, params: dict | None = None) -> dict:
        """The result of one command in this page's session."""
        return self.browser.call(method, params, self.session, self.deadline)

    def wait(self, method: str) -> dict:
        """The params of this page's next ``method`` event."""
        return self.browser.event(method, self.session, self.deadline)

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (a promise is awaited)."""
        res = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True})
        if "exceptionDetails" in res:
            raise BrowserError(f"script failed: {res['exceptionDetails'].get('text', '')}")
        return res["result"].get("value")

    def print_pdf(self, **params) -> bytes:
        """The page printed (Page.printToPDF with ``params``), as PDF bytes."""
        return base64.b64decode(self.call("Page.printToPDF", params)["data"])
