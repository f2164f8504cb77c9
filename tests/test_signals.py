"""Ctrl-C and SIGTERM deferred to the caller's check (srah_ompl.experiments.signals)."""

from __future__ import annotations

import signal
import threading

import pytest

from srah_ompl.experiments.signals import deferred_interrupts


class Stop(Exception):
    pass


@pytest.fixture
def raising_sigterm():
    calls = []

    def handler(signum, frame):
        calls.append(signum)
        raise Stop

    previous = signal.signal(signal.SIGTERM, handler)
    yield calls
    signal.signal(signal.SIGTERM, previous)


def test_a_signal_is_handled_at_the_check_not_where_it_arrives(raising_sigterm):
    with pytest.raises(Stop):
        with deferred_interrupts() as check:
            signal.raise_signal(signal.SIGTERM)
            signal.raise_signal(signal.SIGTERM)
            assert raising_sigterm == []  # recorded only
            check()
    # the first raised at the check, the second on leaving: none is lost
    assert raising_sigterm == [signal.SIGTERM, signal.SIGTERM]
    assert signal.getsignal(signal.SIGTERM).__name__ == "handler"  # restored


def test_a_signal_left_unchecked_is_handled_on_leaving(raising_sigterm):
    with pytest.raises(Stop):
        with deferred_interrupts():
            signal.raise_signal(signal.SIGTERM)
            assert raising_sigterm == []
    assert raising_sigterm == [signal.SIGTERM]


def test_sigint_reaches_the_default_handler_as_keyboard_interrupt():
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupts() as check:
            signal.raise_signal(signal.SIGINT)
            check()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_outside_the_main_thread_nothing_is_deferred(raising_sigterm):
    seen = []

    def body():
        with deferred_interrupts() as check:
            seen.append(signal.getsignal(signal.SIGTERM).__name__)
            check()

    t = threading.Thread(target=body)
    t.start()
    t.join(timeout=30)
    assert seen == ["handler"]
