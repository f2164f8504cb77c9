"""Ctrl-C and SIGTERM acted on where the caller chooses, not wherever they arrive.

Python runs a signal's handler in the main thread between two bytecodes, and an exception
raised there (KeyboardInterrupt, or the command line's SIGTERM exception) can leave a
``threading`` lock that the main thread was taking or giving back in a broken state. The
process-pool executor's own thread then fails on that lock, or on a future cancelled under
it, and prints a traceback in the middle of an orderly interrupt. Inside
:func:`deferred_interrupts` the signals are only recorded; ``check()`` then calls the
handlers that were installed, at a point where nothing is half done.

Examples
--------
>>> with deferred_interrupts() as check:
...     check()                       # nothing arrived: nothing happens
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Iterator

__all__ = ["deferred_interrupts", "POLL_S"]

#: How long a caller that waits under :func:`deferred_interrupts` should wait at most
#: between two checks (seconds): the delay between a Ctrl-C and its effect.
POLL_S = 0.2


@contextlib.contextmanager
def deferred_interrupts(
        signums: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM)) -> Iterator[Callable[[], None]]:
    """Record ``signums`` instead of handling them; yield ``check``, which hands the ones
    received to the handlers installed before (in the order they came), so that their
    exception is raised from ``check``. Only signals with a Python handler are deferred, and
    only in the main thread (elsewhere ``check`` does nothing). Leaving the block restores
    the handlers and then checks once more, so that no signal is lost."""
    received: list[int] = []
    previous: dict[int, Callable] = {}

    def record(signum: int, frame: object) -> None:
        received.append(signum)

    def check() -> None:
        while received:
            signum = received.pop(0)
            previous[signum](signum, None)

    try:
        for signum in signums:
            handler = signal.getsignal(signum)
            if callable(handler):
                previous[signum] = handler
                signal.signal(signum, record)
    except ValueError:  # not the main thread: signals are handled there only
        previous.clear()
    try:
        yield check
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        check()
