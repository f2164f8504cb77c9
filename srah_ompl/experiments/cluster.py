"""Running tasks on a Dask cluster (the optional ``cluster`` extra: ``dask[distributed]``).

The client process submits the tasks and receives their results as they finish; it alone
writes the results database. Workers need the package installed (and any map files at the
same paths); they compute trials and send rows back.

``distributed`` is imported inside the functions, never at module level: without Dask the
package works as before, and only ``--scheduler`` / ``--cluster`` fail, with one line.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import re
from collections.abc import Callable, Iterator, Sequence
from typing import Any

__all__ = ["DaskMissing", "ClusterError", "require", "check_address", "open_client",
           "wait_for_a_worker", "WORKER_TIMEOUT_S",
           "worker_count",
           "warm_workers", "run_tasks", "describe_failure", "INSTALL_HINT"]

INSTALL_HINT = 'pip install "srah-ompl[cluster]"'
RESUME = "the finished trials are saved: run the same command again to resume"


class DaskMissing(ImportError):
    """``distributed`` is not installed."""


class ClusterError(RuntimeError):
    """The scheduler cannot be reached, or the connection to it was lost."""


#: The protocols of a Dask scheduler address.
SCHEMES = ("tcp", "tls", "ucx", "ws", "wss")
_HOST_PORT = re.compile(r"^(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


def check_address(address: str) -> str:
    """A scheduler address ``[PROTOCOL://]HOST:PORT``, checked before Dask sees it.

    Raises ValueError naming the address and what is wrong.

    Examples
    --------
    >>> check_address("tcp://10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    >>> check_address("foo://bar")
    Traceback (most recent call last):
    ...
    ValueError: scheduler address 'foo://bar': unknown protocol 'foo' (use tcp, tls, ucx, ws or wss)
    """
    text = str(address)
    shown = repr(text) if len(text) <= 80 else repr(text[:79] + "…")
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme not in SCHEMES:
        raise ValueError(f"scheduler address {shown}: unknown protocol {scheme[:20]!r} (use "
                         f"{', '.join(SCHEMES[:-1])} or {SCHEMES[-1]})")
    m = _HOST_PORT.match(rest)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        raise ValueError(f"scheduler address {shown}: expected {scheme}://HOST:PORT with a "
                         "port in [1, 65535]")
    return text


def require() -> None:
    """Raise DaskMissing unless ``distributed`` can be imported."""
    try:
        import distributed  # noqa: F401  (only to see whether it is there)
    except ImportError as exc:
        raise DaskMissing(f"Dask is not installed: {INSTALL_HINT}") from exc


#: Loggers of the Dask client that print tracebacks when the scheduler goes away; the run
#: reports that in one line (ClusterError) instead.
_CLIENT_LOGGERS = ("distributed.client", "distributed.core", "distributed.comm",
                   "distributed.batched", "distributed.utils")
#: The default of --worker-timeout: how long a run waits for a first worker to join.
WORKER_TIMEOUT_S = 120.0


@contextlib.contextmanager
def _quiet_client_logs() -> Iterator[None]:
    loggers = [logging.getLogger(name) for name in _CLIENT_LOGGERS]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def wait_for_a_worker(client: Any, timeout: float) -> None:
    """Wait until at least one worker has joined; ClusterError after ``timeout`` seconds."""
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, asyncio.TimeoutError):
        address = getattr(client.scheduler, "address", None) or "?"
        raise ClusterError(f"no Dask worker joined the scheduler at {address} within "
                           f"{timeout:g} s (--worker-timeout); start workers with "
                           f"`dask worker {address}`") from None
    except OSError as exc:
        raise ClusterError(f"lost the Dask scheduler while waiting for workers ({exc}); "
                           f"{RESUME}") from None


@contextlib.contextmanager
def open_client(scheduler: str | None = None, local_workers: int | None = None, *,
                worker_timeout: float = WORKER_TIMEOUT_S) -> Iterator[Any]:
    """A ``distributed.Client`` of the scheduler at ``scheduler`` (``tcp://host:port``), or
    of a LocalCluster of ``local_workers`` single-threaded worker processes on 127.0.0.1,
    closed (with the cluster) on exit. Waits up to ``worker_timeout`` seconds for a first
    worker (ClusterError when none joins). The client's own error logs are silenced while
    it is open: a lost scheduler is reported once, as a ClusterError."""
    require()
    with _quiet_client_logs():
        with _open_client(scheduler, local_workers) as client:
            wait_for_a_worker(client, worker_timeout)
            yield client


@contextlib.contextmanager
def _open_client(scheduler: str | None, local_workers: int | None) -> Iterator[Any]:
    from distributed import (  # an optional extra: imported when used
        Client,
        LocalCluster,
    )

    cluster = None
    try:
        if local_workers is not None:
            # Everything on 127.0.0.1, the status page (when bokeh is installed) on a free port.
            cluster = LocalCluster(n_workers=local_workers, threads_per_worker=1,
                                   processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0")
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler)
            except (OSError, TimeoutError) as exc:
                raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        try:
            yield client
        finally:
            with contextlib.suppress(Exception):
                client.close(timeout=10)
    finally:
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=20)


def worker_count(client: Any) -> int:
    """Workers connected now (at least 1, so that it can divide)."""
    try:
        return max(1, len(client.scheduler_info(n_workers=-1)["workers"]))
    except TypeError:  # an older distributed without n_workers
        return max(1, len(client.scheduler_info()["workers"]))
    except (OSError, KeyError):
        return 1


def _warm_up_plugin(warm_up: Callable[[], None]) -> Any:
    from distributed.diagnostics.plugin import WorkerPlugin  # optional extra

    class WarmUp(WorkerPlugin):
        """Runs ``warm_up`` once in every worker, including workers that join later or are
        restarted after a crash, before the worker runs a task."""

        idempotent = False

        def __init__(self, fn: Callable[[], None]) -> None:
            self.fn = fn

        def setup(self, worker: Any) -> None:
            self.fn()

    return WarmUp(warm_up)


def warm_workers(client: Any, warm_up: Callable[[], None]) -> None:
    """Run ``warm_up`` (a picklable callable) in every worker, now and on every worker that
    starts later. Raises ClusterError when the workers cannot run it (the package is
    missing there, typically)."""
    try:
        client.register_plugin(_warm_up_plugin(warm_up), name="srah-warm-up")
    except (OSError, TimeoutError) as exc:
        raise ClusterError(f"lost the Dask scheduler while preparing the workers ({exc}); "
                           f"{RESUME}") from None
    except Exception as exc:
        raise ClusterError(
            f"the Dask workers could not prepare ({type(exc).__name__}: {exc}); every worker "
            "needs srah-ompl installed and the scenario's map files at the same paths") from None


def describe_failure(exc: BaseException) -> str:
    """One line on why a task failed."""
    if _killed_worker(exc):
        tries = getattr(exc, "allowed_failures", None)
        last = getattr(getattr(exc, "last_worker", None), "address", None)
        return ("KilledWorker: every worker that ran it died"
                + (f" ({tries + 1} worker{'s' * (tries > 0)}"
                   + (f", the last {last})" if last else ")") if isinstance(tries, int) else "")
                + "; a crash in native code, or too little memory? See the workers' logs")
    return f"{type(exc).__name__}: {exc}"


def _killed_worker(exc: BaseException) -> bool:
    return type(exc).__name__ == "KilledWorker"


def run_tasks(
    client: Any,
    fn: Callable[..., Any],
    tasks: Sequence[tuple],
    on_result: Callable[[int, Any], None],
    *,
    retries: int = 1,
) -> list[tuple[int, BaseException]]:
    """Run ``fn(*tasks[i])`` for every i on the cluster; call ``on_result(i, result)`` in
    this thread as each one finishes. Return ``(i, exception)`` for the tasks that failed:
    raised ``retries + 1`` times, or killed every worker that ran them (KilledWorker: a
    worker that dies has its task run again elsewhere, up to the scheduler's
    ``distributed.scheduler.allowed-failures``). Raises ClusterError when the connection to
    the scheduler is lost; tasks not finished then are cancelled.

    A worker that dies takes down every task assigned to it, so a task waiting behind one
    that crashes its workers can fail with it. When several tasks failed so, each is run
    once more alone, and only those that fail alone are returned.
    """
    failures = _run_batch(client, fn, tasks, range(len(tasks)), on_result, retries)
    killed = [i for i, exc in failures if _killed_worker(exc)]
    if len(killed) < 2:
        return failures
    failures = [(i, exc) for i, exc in failures if not _killed_worker(exc)]
    for i in killed:
        failures += _run_batch(client, fn, tasks, [i], on_result, retries)
    return sorted(failures, key=lambda f: f[0])


def _run_batch(client, fn, tasks, indices, on_result, retries) -> list[tuple[int, BaseException]]:
    from distributed import as_completed  # optional extra

    futures = {client.submit(fn, *tasks[i], retries=retries, pure=False): i for i in indices}
    failures: list[tuple[int, BaseException]] = []
    try:
        for future in as_completed(futures):
            i = futures.pop(future)
            # result() rather than as_completed(with_results=True): a result lost with a
            # worker after the task finished is computed again, and result() waits for it.
            try:
                result = future.result()
            except BaseException as exc:  # the scheduler's cancellation is a BaseException
                if future.cancelled():  # the client lost the scheduler, or someone cancelled
                    reason = getattr(exc, "reason", None) or "cancelled"
                    address = getattr(client.scheduler, "address", None) or "?"
                    raise ClusterError(
                        f"lost the Dask scheduler at {address} ({reason}); {RESUME}") from None
                if not isinstance(exc, Exception):
                    raise
                failures.append((i, exc))
            else:
                on_result(i, result)
            future.release()
    except BaseException:
        with contextlib.suppress(Exception):
            client.cancel(list(futures), force=True)
        raise
    return failures
