"""A fork server ("zygote") for tests/test_fuzz_cli.py: ``gam`` runs without a Python start-up.

A hostile case is refused in milliseconds, but ``python -m gam`` spends ~1.8 s of CPU starting
Python and importing scipy, skfem, numba, pandas and Dask first. This process imports
:mod:`gam.cli`, every command module and what they import lazily once (:data:`PREIMPORT`), then
serves requests: for each it forks (``os.fork``) a child that applies the case's limits, changes
to its directory, points fds 0/1/2 at /dev/null, /dev/null and a file, and runs
``gam/__main__.py`` as ``python -m gam`` does (``runpy``, ``sys.exit(cli.main())``), with the
interpreter's exit semantics (:func:`_run`). The server waits for the child with a wall-clock
deadline (SIGKILL to its process group after it) and answers with the exit status, the CPU
seconds, the peak resident set and the processes of the child's group left behind.

It is a process of its own, started by the test with ``sys.executable -c`` (not the pytest
worker: execnet's threads would be copied by ``fork`` in whatever state they hold locks), and
single-threaded when it forks (:func:`main` checks ``/proc/self/task``; pyarrow's jemalloc
background thread is switched off by the caller, ``JE_ARROW_MALLOC_CONF``, which jemalloc reads
once, at the server's import of pyarrow; its children inherit that allocator without the thread,
and the variable is removed after the imports, so the commands see the test's environment).

Protocol: pickled dicts, each preceded by its length (8 bytes, big-endian), on the server's
standard input (requests) and standard output (replies); the first reply is ``ready`` (the
server's own size after the imports). A request: ``argv`` (or ``code``, Python source run in
place of gam: the self-test's failing children), ``cwd``, ``stderr`` (a path), ``cpu_s``,
``wall_s``, ``address_space`` (RLIMIT_AS in bytes; the child starts with the server's size,
``ready["vm"]``) and optionally ``grace_s`` (:data:`LEFTOVER_GRACE_S`).
"""

from __future__ import annotations

import atexit
import ctypes
import importlib
import os
import pickle
import pkgutil
import resource
import runpy
import select
import signal
import subprocess
import sys
import threading
import time
import traceback

#: Third-party modules gam imports inside functions (grep "^    import" gam/) and those that
#: pandera and pandas import on the first validation of a CSV (0.2 s of every trials and
#: ledger case otherwise), on top of every gam module but the entry point, plotting and reports.
PREIMPORT = ("dask", "distributed", "pyarrow", "pyarrow.parquet", "pymoo.optimize",
             "pymoo.core.problem", "pymoo.algorithms.moo.nsga2", "skfem", "skfem.helpers",
             "scipy.sparse.linalg", "tqdm", "encodings.utf_8_sig", "pandas.io.formats.string",
             "pyarrow.pandas_compat", "pandera.backends.pandas.register",
             "pandera.strategies.pandas_strategies", "pandera.api.geopandas.container")
_SKIP = ("gam.__main__", "gam.jit", "gam.plotting", "gam.reports")
#: Exit status of a child whose set-up (limits, directory, descriptors) failed: no gam status.
SETUP_FAILED = 125
#: Seconds the server waits, unless a request says ``grace_s``, for processes the child left in
#: its group to end by themselves.
LEFTOVER_GRACE_S = 2.0
_PR_SET_CHILD_SUBREAPER = 36


def _preimport() -> int:
    """Import gam's command modules, the rest of gam and :data:`PREIMPORT`; module count."""
    import gam

    for info in pkgutil.walk_packages(gam.__path__, "gam."):
        if not info.name.startswith(_SKIP):
            importlib.import_module(info.name)
    for name in PREIMPORT:
        importlib.import_module(name)
    return len(sys.modules)


def _status_kib(field: str) -> int:
    """A ``/proc/self/status`` size (VmSize, VmRSS) of this process, in bytes."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise LookupError(field)


def send(fd: int, obj) -> None:
    """Write ``obj`` to ``fd`` as one message."""
    data = pickle.dumps(obj)
    view = memoryview(len(data).to_bytes(8, "big") + data)
    while view:
        view = view[os.write(fd, view):]


def _read_exactly(fd: int, n: int) -> bytes | None:
    chunks = []
    while n:
        chunk = os.read(fd, n)
        if not chunk:
            return None
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def receive(fd: int):
    """The next message on ``fd`` (None at end of file)."""
    head = _read_exactly(fd, 8)
    body = None if head is None else _read_exactly(fd, int.from_bytes(head, "big"))
    return None if body is None else pickle.loads(body)


def _exit_code(exc: SystemExit) -> int:
    """The status the interpreter exits with for an uncaught SystemExit (Python/pythonrun.c):
    None is 0, an int itself, anything else is printed to stderr and gives 1."""
    if exc.code is None:
        return 0
    if isinstance(exc.code, int):
        return exc.code & 0xFF
    print(exc.code, file=sys.stderr)
    return 1


def _run(request) -> int:
    """Run the request's program as the interpreter would; its exit status (one difference: an
    uncaught KeyboardInterrupt is 1 here, a SIGINT death in Python; gam's own handler in
    :func:`gam.cli.run` makes it 130 before either sees it)."""
    try:
        if "code" in request:
            exec(compile(request["code"], "<fork-server self-test>", "exec"),
                 {"__name__": "__main__"})
        else:
            sys.argv = ["gam", *request["argv"]]         # run_module puts __main__.py first
            runpy.run_module("gam", run_name="__main__", alter_sys=True)
        status = 0
    except SystemExit as exc:
        status = _exit_code(exc)
    except BaseException:  # noqa: B036 - what the interpreter does with an uncaught exception
        sys.excepthook(*sys.exc_info())
        status = 1
    return _finalize(status)


def _finalize(status: int) -> int:
    """The interpreter's exit: join non-daemon threads, run atexit handlers (multiprocessing's
    joins a Dask cluster's processes), flush stdout (a failure is status 120) and stderr."""
    threading._shutdown()                                # type: ignore[attr-defined]
    atexit._run_exitfuncs()
    try:
        sys.stdout.flush()
    except Exception:  # noqa: BLE001 - reported as the interpreter reports it
        print("Exception ignored while flushing sys.stdout:", file=sys.stderr)
        traceback.print_exc()
        status = 120
    try:
        sys.stderr.flush()
    except Exception:  # noqa: BLE001 - nowhere left to say it
        pass
    return status


def _child(request, channel: tuple[int, int]) -> None:
    """The forked child: limits, directory, descriptors, then the program; never returns."""
    status = SETUP_FAILED
    try:
        os.setpgid(0, 0)                 # its own group: the deadline kills what it started
        for fd in channel:
            os.close(fd)
        cpu = request["cpu_s"]
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
        space = request["address_space"]
        resource.setrlimit(resource.RLIMIT_AS, (space, space))
        os.chdir(request["cwd"])
        null = os.open(os.devnull, os.O_RDWR)
        err = os.open(request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        for fd, target in ((0, null), (1, null), (2, err)):
            os.dup2(target, fd)
        os.close(null)
        os.close(err)
        status = _run(request)
    except BaseException:  # noqa: B036 - a set-up failure must not run the server's loop
        traceback.print_exc()
    finally:
        os._exit(status)


def _leftovers(group: int, grace_s: float) -> bool:
    """Whether processes of ``group`` outlived its leader by ``grace_s`` (a Dask worker not torn
    down; they are killed). Those that end within it are reaped here, their subreaper:
    multiprocessing's resource tracker ends only when its parent's pipe closes."""
    deadline = time.monotonic() + grace_s
    killed = False
    while True:
        try:
            while os.waitpid(-group, os.WNOHANG)[0]:
                pass
        except ChildProcessError:
            pass
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return killed
        if time.monotonic() > deadline:
            os.killpg(group, signal.SIGKILL)
            killed = True
        time.sleep(0.01)


def _serve_one(request, channel: tuple[int, int]) -> dict:
    sys.stdout.flush()
    sys.stderr.flush()
    vm_size, rss = _status_kib("VmSize"), _status_kib("VmRSS")
    pid = os.fork()
    if pid == 0:
        _child(request, channel)
    try:
        os.setpgid(pid, pid)             # also here: killpg must not find the group missing
    except OSError:
        pass
    pidfd = os.pidfd_open(pid)
    try:
        killed = not select.select([pidfd], [], [], request["wall_s"])[0]
    finally:
        os.close(pidfd)
    if killed:
        os.killpg(pid, signal.SIGKILL)
    _, status, usage = os.wait4(pid, 0)
    leftovers = _leftovers(pid, request.get("grace_s", LEFTOVER_GRACE_S))
    return {"status": os.waitstatus_to_exitcode(status), "killed": killed,
            "cpu_s": usage.ru_utime + usage.ru_stime, "max_rss": usage.ru_maxrss * 1024,
            "inherited_rss": rss, "inherited_vm": vm_size, "leftovers": leftovers}


def _threads() -> int:
    return len(os.listdir("/proc/self/task"))


def main(unset_jemalloc_conf: bool = False) -> None:
    """Import, report ``ready``, then serve requests on fds 0/1 until the caller closes them."""
    channel = (os.dup(0), os.dup(1))
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(2, 1)                        # a stray print must not corrupt the replies
    os.close(null)
    modules = _preimport()
    # the bootstrap's entry for this file: a command's imports see sys.path as python -m gam
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:] = [p for p in sys.path if p != here]
    if unset_jemalloc_conf:
        os.environ.pop("JE_ARROW_MALLOC_CONF", None)
    # the zygote adopts what a child leaves behind, so that _leftovers can see and reap it
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    ready = {"ready": _threads() == 1, "threads": _threads(), "modules": modules,
             "vm": _status_kib("VmSize"), "rss": _status_kib("VmRSS")}
    send(channel[1], ready)
    if not ready["ready"]:
        os._exit(1)
    while (request := receive(channel[0])) is not None:
        send(channel[1], _serve_one(request, channel))
    os._exit(0)                          # nothing to finalize: 0.7 s of module teardown saved


class Zygote:
    """The test's end of a fork server: started in ``__init__``, one case per :meth:`run`.

    Parameters
    ----------
    root : the checkout whose ``gam`` the server imports (its PYTHONPATH and directory).
    log : file for the server's own stderr (shown when it fails).
    """

    #: Seconds to wait for the imports; a case's wait is its wall limit plus the grace.
    START_S = 120

    def __init__(self, root, log):
        env = {**os.environ, "PYTHONPATH": str(root)}
        ours = "JE_ARROW_MALLOC_CONF" not in env
        env.setdefault("JE_ARROW_MALLOC_CONF", "background_thread:false")
        here = os.path.dirname(os.path.abspath(__file__))
        code = (f"import sys; sys.path.insert(0, {here!r}); import fork_server; "
                f"fork_server.main(unset_jemalloc_conf={ours})")
        self._log = open(log, "w+")
        self._proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=self._log, cwd=root,
                                      env=env, bufsize=0)
        self.info = self._reply(self.START_S)
        if not self.info["ready"]:
            raise RuntimeError(f"fork server has {self.info['threads']} threads after its "
                               "imports: fork would copy them half-way")

    def _reply(self, timeout: float) -> dict:
        fd = self._proc.stdout.fileno()
        reply = receive(fd) if select.select([fd], [], [], timeout)[0] else None
        if reply is None:
            self._proc.kill()
            self._log.seek(0)
            raise RuntimeError(f"fork server gave no reply within {timeout} s: "
                               f"{self._log.read()[-2000:]}")
        return reply

    def run(self, **request) -> dict:
        """Run one request (see the module's docstring); the server's reply."""
        send(self._proc.stdin.fileno(), request)
        return self._reply(request["wall_s"] + LEFTOVER_GRACE_S + 30)

    def close(self) -> None:
        """End the server (it ends when its input does) and wait for it."""
        self._proc.stdin.close()
        try:
            self._proc.wait(timeout=30)
        finally:
            self._proc.kill()
            self._proc.stdout.close()
            self._log.close()
