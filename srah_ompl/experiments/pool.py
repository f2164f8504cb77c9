"""A process pool whose workers never outlive the process that started them.

:class:`WorkerPool` wraps a :class:`concurrent.futures.ProcessPoolExecutor` and keeps its
own record of the worker processes (each worker reports its pid when it starts), so that
:meth:`WorkerPool.stop` ends them at once, tasks in flight included, without reaching into
the executor's list of processes (from Python 3.14 the executor's own ``kill_workers()``
does it). (It does close the executor's result pipe for writing, so that a result half
sent by a killed worker cannot leave the executor waiting for ever; ``tests/test_pool.py``
fails when the private attribute this needs is gone.)
Each worker also watches its parent: when the main process dies, however it dies (SIGKILL
included), the workers exit instead of running on as orphans. On Linux the kernel sends
them SIGKILL (``PR_SET_PDEATHSIG``); elsewhere, and as a second line on Linux, a daemon
thread notices the parent pid change.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import ctypes.util
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

__all__ = ["WorkerPool"]

#: How often a worker's watchdog thread checks that its parent is alive (seconds).
WATCH_INTERVAL = 0.25

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Ask the Linux kernel to SIGKILL this process when its parent exits."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # no libc or no prctl: the watchdog thread remains
        pass


def _watch_parent(parent: int) -> None:
    while True:
        if os.getppid() != parent:  # re-parented: the main process is gone
            os._exit(1)
        time.sleep(WATCH_INTERVAL)


def _init_worker(parent: int, pids: Any, initializer: Callable[[], None] | None) -> None:
    """Initialiser of every worker: report the pid, follow the parent, ignore Ctrl-C, and
    end at once on SIGTERM."""
    # Ctrl-C at a terminal reaches the whole process group; the main process handles it
    # and stops the workers, which must not die half-way through sending a result.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # A fork inherits the main process's Python SIGTERM handler (the CLI's, which raises
    # to stop the run): in a worker it would print a traceback when the executor ends the
    # workers after another one died. A worker ends quietly instead.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()
    if os.getppid() != parent:  # the parent died before the kernel was told to watch it
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="srah-parent-watch",
                     daemon=True).start()
    pids.put(os.getpid())
    if initializer is not None:
        initializer()


def _is_child(pid: int) -> bool:
    """Whether ``pid`` is still a child of this process (so not a reused pid)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
    except FileNotFoundError:
        return False
    except OSError:
        return True  # no /proc: trust the pid, which stays ours until it is reaped
    return int(stat.rpartition(b")")[2].split()[1]) == os.getpid()


class WorkerPool:
    """``workers`` processes running submitted calls; they end with this process.

    Use as a context manager, or call :meth:`shutdown`. :meth:`stop` kills the workers
    now (for Ctrl-C or SIGTERM): their running tasks are lost, finished results are not.
    """

    def __init__(self, workers: int, initializer: Callable[[], None] | None = None) -> None:
        ctx = mp.get_context()
        self._pid_queue = ctx.SimpleQueue()
        self._pids: set[int] = set()
        self.executor = cf.ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_init_worker,
            initargs=(os.getpid(), self._pid_queue, initializer))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        return self.executor.submit(fn, *args, **kwargs)

    def pids(self) -> set[int]:
        """Pids of the workers started so far (some may have exited since)."""
        while not self._pid_queue.empty():
            self._pids.add(self._pid_queue.get())
        return set(self._pids)

    def stop(self) -> None:
        """Kill every worker now; pending tasks are cancelled."""
        kill_workers = getattr(self.executor, "kill_workers", None)  # Python 3.14+
        if kill_workers is not None:
            kill_workers()
        else:
            for pid in self.pids():
                if _is_child(pid):
                    try:
                        os.kill(pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
        self._close_result_writer()

    def _close_result_writer(self) -> None:
        """Close this process's end for writing of the executor's result pipe.

        A worker killed half-way through sending a result leaves part of a message in the
        pipe, and the executor's thread waits for the rest of it for ever, as long as any
        process holds the pipe open for writing: this one does (it forked the workers with
        it) but never writes to it. Closed here, the dead workers' ends close with them and
        the thread reads end-of-file, marks the pool broken and ends, so shutdown() returns.
        This reaches into the executor (CPython names the queue ``_result_queue``, and its
        end for writing ``_writer``); without them it does nothing, and
        ``tests/test_pool.py`` fails.
        """
        queue = getattr(self.executor, "_result_queue", None)
        writer = getattr(queue, "_writer", None)
        if writer is not None:
            writer.close()

    def shutdown(self) -> None:
        """Wait for the workers to exit (after the tasks in flight, unless stopped)."""
        self.executor.shutdown(wait=True, cancel_futures=True)
        self._pid_queue.close()

    def __enter__(self) -> "WorkerPool":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.shutdown()
