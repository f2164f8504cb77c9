"""Map files: the Moving AI grid format (``.map``)."""

from __future__ import annotations

from pathlib import Path as FilePath

import numpy as np

__all__ = ["MapError", "load_movingai_map", "load_map", "PASSABLE"]

#: Moving AI terrain: '.', 'G' passable, 'S' swamp (passable); '@', 'O', 'T', 'W' blocked.
PASSABLE = frozenset(".GS")
_BLOCKED = frozenset("@OTW")


class MapError(ValueError):
    """A malformed map file; the message names the file and the line."""


def load_movingai_map(path: str | FilePath) -> np.ndarray:
    """Read a Moving AI ``.map`` file as ``blocked[row, col]`` with row 0 at the bottom.

    The file's first text row is the top of the map (its y = 0), so rows are flipped once,
    here. LF and CRLF line endings are accepted.
    """
    path = FilePath(path)
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{path}: cannot read: {exc}") from None
    header = {}
    expected = ("type", "height", "width")
    for i, key in enumerate(expected):
        parts = lines[i].split() if i < len(lines) else []
        if len(parts) != 2 or parts[0] != key:
            raise MapError(f"{path}:{i + 1}: expected '{key} ...', got {lines[i] if i < len(lines) else 'end of file'!r}")
        header[key] = parts[1]
    if len(lines) < 4 or lines[3].strip() != "map":
        raise MapError(f"{path}:4: expected 'map'")
    try:
        h, w = int(header["height"]), int(header["width"])
    except ValueError:
        raise MapError(f"{path}: height and width must be integers") from None
    rows = lines[4:4 + h]
    if len(rows) < h:
        raise MapError(f"{path}: {h} map rows announced, {len(rows)} found (truncated file?)")
    blocked = np.zeros((h, w), dtype=bool)
    for i, row in enumerate(rows):
        if len(row) != w:
            raise MapError(f"{path}:{i + 5}: row has {len(row)} characters, width is {w}")
        bad = set(row) - PASSABLE - _BLOCKED
        if bad:
            raise MapError(f"{path}:{i + 5}: unknown terrain character {sorted(bad)[0]!r}")
        blocked[h - 1 - i] = [ch not in PASSABLE for ch in row]
    return blocked


def load_map(path: str | FilePath) -> np.ndarray:
    """Read a map file by its extension (``.map``: Moving AI)."""
    path = FilePath(path)
    if path.suffix == ".map":
        return load_movingai_map(path)
    raise MapError(f"{path}: unknown map format {path.suffix!r} (expected a Moving AI .map)")
