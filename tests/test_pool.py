"""The worker pool's reliance on CPython: the private result pipe it closes, and
``kill_workers()`` where the Python has it (the shutdown behaviour is in test_runner.py)."""

from __future__ import annotations

from multiprocessing.connection import Connection

from srah_ompl.experiments.pool import WorkerPool


def test_the_private_result_pipe_that_stop_closes_exists_in_this_python():
    # stop() closes executor._result_queue._writer so that a result half sent by a killed
    # worker cannot hang shutdown; if CPython renames either, this fails instead.
    pool = WorkerPool(1)
    try:
        writer = pool.executor._result_queue._writer
        assert isinstance(writer, Connection) and not writer.closed
        pool.stop()
        assert writer.closed
    finally:
        pool.shutdown()


def test_stop_uses_the_executors_kill_workers_where_python_has_it():
    pool = WorkerPool(1)
    calls = []
    pool.executor.kill_workers = lambda: calls.append("kill_workers")  # as on Python 3.14+
    try:
        assert pool.submit(int, "7").result(timeout=60) == 7
        pool.stop()
        assert calls == ["kill_workers"]
    finally:
        del pool.executor.kill_workers
        pool.stop()  # this Python's own way, so that shutdown() does not wait
        pool.shutdown()
