"""Progress on stderr: a tqdm bar with the time left on a terminal, one line per run elsewhere."""

from __future__ import annotations

import sys
import time

from tqdm import tqdm

__all__ = ["Progress"]


class Progress:
    """Counts finished trials; draws ``label: 40%|####      | 40/100 [00:12<00:18, ...]``.

    Off a terminal (output piped to a file or a CI log) no bar is drawn, and :meth:`close`
    writes one line instead: ``label: 100/100 trial runs in 30 s``.

    Parameters
    ----------
    total : int
        Number of trials to run.
    label : str
        Shown before the bar (the scenario's name).
    enabled : bool or None, optional
        None (default): the bar on a terminal, the closing line elsewhere; False: nothing
        (``--quiet``); True: the bar wherever ``stream`` is.
    stream : file-like, optional
        Where to draw (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> bar = Progress(10, "demo", stream=out)  # not a terminal: one line at the end
    >>> bar.update(4); bar.update(6); out.getvalue()
    ''
    >>> bar.close(); bar.done, out.getvalue().startswith("demo: 10/10 trial runs in ")
    (10, True)
    """

    def __init__(self, total: int, label: str, enabled: bool | None = None, stream=None) -> None:
        self.stream = stream or sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        terminal = bool(isatty()) if isatty else False
        self.enabled = terminal if enabled is None else enabled
        self.total, self.label, self.done = total, label, 0
        self._line = enabled is None and not terminal
        self._started = time.monotonic()
        self._bar = None
        if self.enabled:
            self._bar = tqdm(total=total, desc=label, file=self.stream, unit="trial",
                             dynamic_ncols=True, mininterval=0.1, leave=True)

    def update(self, n: int) -> None:
        """Count ``n`` more finished trials."""
        self.done += n
        if self._bar is not None:
            self._bar.update(n)

    def close(self) -> None:
        """End the bar's line, or write the closing line off a terminal (once)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self._line:
            seconds = time.monotonic() - self._started
            print(f"{self.label}: {self.done}/{self.total} trial runs in {seconds:.0f} s",
                  file=self.stream, flush=True)
            self._line = False
