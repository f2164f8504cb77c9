"""The progress bar: drawn with the time left on a terminal, silent elsewhere or when quiet."""

from __future__ import annotations

import io

from srah_ompl.cli import _progress_callback
from srah_ompl.progress import Progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_bar_on_a_terminal_shows_count_and_time_left():
    out = Terminal()
    bar = Progress(4, "demo", stream=out)
    for _ in range(4):
        bar.update(1)
    bar.close()
    text = out.getvalue()
    assert "demo" in text and "4/4" in text and "<" in text  # [elapsed<remaining]
    assert text.endswith("\n") and bar.done == 4


def test_silent_off_a_terminal_and_when_disabled():
    for stream, enabled in ((io.StringIO(), None), (Terminal(), False)):
        bar = Progress(3, "demo", enabled=enabled, stream=stream)
        bar.update(3)
        bar.close()
        assert stream.getvalue() == "" and bar.done == 3


def test_quiet_callback_draws_nothing(capsys):
    update, close = _progress_callback("demo", quiet=True)
    update(1, 2)
    update(1, 2)
    close()
    assert capsys.readouterr().err == ""
