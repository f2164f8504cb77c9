"""Reading map files: the one error every map loader raises and the bounded reads they share.

Every problem with an input file raises :class:`MapError` (a ValueError) whose message names
the file, and the line where there is one. A map, image or ``.scen`` file is read whole, as
a regular file of at most ``MAX_DATA_BYTES`` (:func:`srah_ompl.base.files.read_regular`), and
a stated size is checked against ``MAX_MAP_PIXELS`` before anything of that size is made.
"""

from __future__ import annotations

from pathlib import Path

from srah_ompl.base.files import read_regular
from srah_ompl.base.limits import MAX_DATA_BYTES, check_pixels

__all__ = ["MapError", "read_map_bytes", "check_map_size"]


class MapError(ValueError):
    """A malformed or unreadable map file; the message names the file (and the line)."""


def read_map_bytes(path: Path) -> bytes:
    """The bytes of a map, image or .scen file: a regular file of at most MAX_DATA_BYTES."""
    try:
        return read_regular(path, MAX_DATA_BYTES)
    except OSError as exc:
        raise MapError(f"{path}: cannot read: {exc.strerror or exc}") from None


def check_map_size(path: Path, width: int, height: int) -> None:
    """Refuse a stated ``width x height`` that is empty or above MAX_MAP_PIXELS (MapError)."""
    try:
        check_pixels(width, height, str(path))
    except ValueError as exc:
        raise MapError(str(exc)) from None
