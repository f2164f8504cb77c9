"""The progress bar: drawn with the time left on a terminal, silent elsewhere or when quiet."""

from __future__ import annotations

import io
import re

from srah_ompl.cli import _progress_callback, main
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


def test_off_a_terminal_one_closing_line_and_silent_when_disabled():
    off = io.StringIO()
    bar = Progress(3, "demo", stream=off)
    bar.update(3)
    assert off.getvalue() == ""  # no bar, no line per trial
    bar.close()
    bar.close()
    assert re.fullmatch(r"demo: 3/3 trial runs in \d+ s\n", off.getvalue()) and bar.done == 3
    quiet = Terminal()
    bar = Progress(3, "demo", enabled=False, stream=quiet)
    bar.update(3)
    bar.close()
    assert quiet.getvalue() == "" and bar.done == 3


def test_srah_run_off_a_terminal_writes_a_line_per_finished_scenario(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text('name = "tiny"\ntrials = 4\n[world]\nsize = 8\ndensity = 0.2\n'
                    '[dynamics]\np_dyn = 0.06\n[[planners]]\nname = "bfs"\n', encoding="utf-8")
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    assert re.search(r"^tiny: 4/4 trial runs in \d+ s$", capsys.readouterr().err, re.M)
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    assert re.search(r"^tiny: 0/0 trial runs in \d+ s$", capsys.readouterr().err, re.M)


def test_quiet_callback_draws_nothing(capsys):
    update, close = _progress_callback("demo", quiet=True)
    update(1, 2)
    update(1, 2)
    close()
    assert capsys.readouterr().err == ""
