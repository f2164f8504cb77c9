"""A progress bar on stderr (tqdm), with the estimated time left, shown only on a terminal."""

from __future__ import annotations

import sys

from tqdm import tqdm

__all__ = ["Progress"]


class Progress:
    """Counts finished trials; draws ``label: 40%|####      | 40/100 [00:12<00:18, ...]``.

    Parameters
    ----------
    total : int
        Number of trials to run.
    label : str
        Shown before the bar (the scenario's name).
    enabled : bool or None, optional
        Draw the bar; None (default) draws it only when ``stream`` is a terminal, so
        output piped to a file or a CI log stays clean.
    stream : file-like, optional
        Where to draw (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> bar = Progress(10, "demo", stream=out)  # not a terminal: silent
    >>> bar.update(4); bar.update(6); bar.close()
    >>> bar.done, out.getvalue()
    (10, '')
    """

    def __init__(self, total: int, label: str, enabled: bool | None = None, stream=None) -> None:
        self.stream = stream or sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = (bool(isatty()) if isatty else False) if enabled is None else enabled
        self.total, self.label, self.done = total, label, 0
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
        """End the bar's line (nothing when disabled)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
