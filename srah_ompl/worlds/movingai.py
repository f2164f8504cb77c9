"""Moving AI grid benchmark files (``.map``, ``.scen``) as ``blocked[row, col]`` and problems.

N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 2012. A ``.map`` file is
``type octile``, ``height H``, ``width W``, ``map``, then H rows of W terrain characters, the
first row being y = 0 (the top). '.', 'G' and 'S' (swamp) are passable; '@', 'O', 'T'
(trees) and 'W' (water) are not. Any other character is an error. A ``.scen`` file (version
1) has one problem per line: bucket, map, width, height, start x, start y, goal x, goal y and
the optimal length for 8-connected moves without corner cutting, separated by tabs.

Maps come in the project's convention, row 0 at the *bottom*: :func:`movingai_to_cell` is
the one conversion of Moving AI coordinates. Every problem with a file raises
:class:`~srah_ompl.worlds.map_input.MapError` naming the file and line.

Examples
--------
>>> movingai_to_cell(3, 0, height=5)  # x = 3 on the top row of a 5-row map
(4, 3)
>>> cell_to_movingai((4, 3), height=5)
(3, 0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from srah_ompl.base.limits import MAX_HEADER_DIGITS, shown
from srah_ompl.worlds.map_input import MapError, check_map_size, read_map_bytes

__all__ = [
    "PASSABLE",
    "BLOCKED_TERRAIN",
    "ScenProblem",
    "load_movingai_map",
    "load_scen",
    "movingai_to_cell",
    "cell_to_movingai",
]

Cell = tuple[int, int]

#: Moving AI terrain: '.', 'G' passable, 'S' swamp (passable); '@', 'O', 'T', 'W' blocked.
PASSABLE = frozenset(".GS")
BLOCKED_TERRAIN = frozenset("@OTW")
_TERRAIN = PASSABLE | BLOCKED_TERRAIN


def movingai_to_cell(x: int, y: int, height: int) -> Cell:
    """The (row, col) cell of Moving AI coordinates (x = column, y = row from the top).

    This is the single place where the top-left origin of Moving AI files becomes the
    bottom-left origin of ``blocked[row, col]``: ``row = height - 1 - y``, ``col = x``.

    Examples
    --------
    >>> movingai_to_cell(0, 0, height=256)
    (255, 0)
    """
    return (int(height) - 1 - int(y), int(x))


def cell_to_movingai(cell: Cell, height: int) -> tuple[int, int]:
    """The Moving AI (x, y) of cell (row, col), the inverse of :func:`movingai_to_cell`.

    Examples
    --------
    >>> cell_to_movingai((255, 0), height=256)
    (0, 0)
    """
    r, c = cell
    return (int(c), int(height) - 1 - int(r))


def _read_lines(path: Path) -> list[str]:
    data = read_map_bytes(path)
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise MapError(f"{path}:{line}: not an ASCII text file") from None
    # splitlines() also splits on form feeds and the like; only LF and CRLF end lines here.
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line[:-1] if line.endswith("\r") else line for line in lines]


def load_movingai_map(path: str | Path) -> np.ndarray:
    """Read a Moving AI ``.map`` file as ``blocked[row, col]`` with row 0 at the bottom.

    Parameters
    ----------
    path : str or Path
        The ``.map`` file; LF or CRLF line endings.

    Returns
    -------
    (H, W) bool array
        True on '@', 'O', 'T' and 'W'; False on '.', 'G' and 'S'.

    Raises
    ------
    MapError
        On a wrong header (``type``, ``height``, ``width``, ``map``), a missing or short
        row, a row longer than the width, an unknown terrain character or extra text after
        the last row; the message names the file and line.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "t.map")
    >>> _ = open(f, "w").write("type octile\\nheight 2\\nwidth 3\\nmap\\n@..\\n.S.\\n")
    >>> load_movingai_map(f).astype(int).tolist()  # the file's last row is row 0
    [[0, 0, 0], [1, 0, 0]]
    """
    path = Path(path)
    lines = _read_lines(path)
    header: dict[str, str] = {}
    for i, key in enumerate(("type", "height", "width")):
        got = lines[i] if i < len(lines) else None
        parts = got.split() if got is not None else []
        if len(parts) != 2 or parts[0] != key:
            what = "the end of the file" if got is None else shown(got)
            raise MapError(f"{path}:{i + 1}: expected '{key} <value>', got {what}")
        header[key] = parts[1]
    if header["type"] != "octile":
        raise MapError(f"{path}:1: map type must be 'octile', got {shown(header['type'])}")
    size = {}
    for i, key in ((1, "height"), (2, "width")):
        text = header[key]
        size[key] = int(text) if text.isdigit() and len(text) <= MAX_HEADER_DIGITS else -1
        if size[key] < 1:
            raise MapError(f"{path}:{i + 1}: {key} must be a positive integer of at most "
                           f"{MAX_HEADER_DIGITS} digits, got {shown(text, 30)}")
    h, w = size["height"], size["width"]
    check_map_size(path, w, h)
    if len(lines) < 4 or lines[3].strip() != "map":
        got = repr(lines[3]) if len(lines) > 3 else "the end of the file"
        raise MapError(f"{path}:4: expected 'map', got {got}")
    rows = lines[4 : 4 + h]
    if len(rows) < h:
        raise MapError(
            f"{path}:{4 + len(rows) + 1}: {h} map rows announced, {len(rows)} found (truncated file?)"
        )
    blocked = np.zeros((h, w), dtype=bool)
    for i, row in enumerate(rows):
        if len(row) != w:
            raise MapError(f"{path}:{i + 5}: row has {len(row)} characters, width is {w}")
        bad = set(row) - _TERRAIN
        if bad:
            ch = min(bad, key=row.index)
            raise MapError(
                f"{path}:{i + 5}: unknown terrain character {ch!r} at column {row.index(ch)}"
            )
        blocked[h - 1 - i] = [ch in BLOCKED_TERRAIN for ch in row]
    for j, extra in enumerate(lines[4 + h :]):
        if extra.strip():
            raise MapError(f"{path}:{5 + h + j}: text after the {h} map rows: {extra[:40]!r}")
    return blocked


@dataclass(frozen=True)
class ScenProblem:
    """One problem of a Moving AI ``.scen`` file, in the project's (row, col) cells.

    Attributes
    ----------
    bucket : int
        The file's difficulty bucket.
    map_name : str
        The map as the file names it (may carry a directory, e.g. ``maps/dao/arena.map``).
    width, height : int
        The map size the file states.
    start, goal : (row, col)
        Converted with :func:`movingai_to_cell` (row 0 at the bottom).
    optimal : float
        The optimal length (8-connected, octile, no corner cutting).
    decimals : int
        Digits after the decimal point with which the file prints ``optimal``; the optimum
        is known to within half a unit of the last digit.
    line : int
        The line of the file (1-based), for messages.
    """

    bucket: int
    map_name: str
    width: int
    height: int
    start: Cell
    goal: Cell
    optimal: float
    decimals: int
    line: int

    @property
    def precision(self) -> float:
        """Half a unit in the last digit the file gives for ``optimal``.

        Files printed with ``%g`` drop trailing zeros ("13" for 13.0000), so at least six
        significant digits are assumed.
        """
        if self.optimal <= 0:
            return 0.5 * 10.0 ** (-self.decimals)
        exponent = math.floor(math.log10(self.optimal))
        significant = exponent + 1 + self.decimals
        return 0.5 * 10.0 ** (exponent + 1 - max(significant, 6))

    @property
    def tolerance(self) -> float:
        """How far a correct optimal cost may lie from ``optimal``: 1e-3, or the file's
        printed precision where that is coarser."""
        return max(1e-3, self.precision)


def load_scen(path: str | Path) -> list[ScenProblem]:
    """Read a Moving AI ``.scen`` file (version 1) into a list of :class:`ScenProblem`.

    Lines are split on tabs (a map name may hold spaces) or, when a line has no tab, on
    whitespace. Blank lines are skipped. A problem whose start equals its goal is kept
    (optimal length 0).

    Raises
    ------
    MapError
        When the first line is not ``version 1`` (or ``version 1.0``), a line has not 9
        fields, a number does not parse, a coordinate lies outside the stated size or the
        optimal length is negative; the message names the file and line.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "t.scen")
    >>> _ = open(f, "w").write("version 1\\n0\\tt.map\\t4\\t3\\t0\\t0\\t3\\t2\\t3.82843\\n")
    >>> p = load_scen(f)[0]
    >>> p.start, p.goal, p.optimal, p.decimals
    ((2, 0), (0, 3), 3.82843, 5)
    """
    path = Path(path)
    lines = _read_lines(path)
    first = lines[0].split() if lines else []
    if len(first) != 2 or first[0] != "version":
        got = repr(lines[0]) if lines else "an empty file"
        raise MapError(f"{path}:1: expected 'version 1', got {got}")
    if first[1] not in ("1", "1.0"):
        raise MapError(f"{path}:1: unsupported .scen version {first[1]!r} (only version 1 is read)")
    problems = []
    for i, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t") if "\t" in line else line.split()
        fields = [f.strip() for f in fields]
        if len(fields) != 9:
            raise MapError(
                f"{path}:{i}: expected 9 fields (bucket, map, width, height, start x, start y, "
                f"goal x, goal y, optimal length), got {len(fields)} (truncated line?)"
            )
        names = ("bucket", "width", "height", "start x", "start y", "goal x", "goal y")
        ints = []
        for name, text in zip(names, [fields[0]] + fields[2:8]):
            try:
                ints.append(int(text))
            except ValueError:
                raise MapError(f"{path}:{i}: {name} must be an integer, got {shown(text)}") from None
        bucket, width, height, sx, sy, gx, gy = ints
        try:
            optimal = float(fields[8])
        except ValueError:
            raise MapError(f"{path}:{i}: optimal length must be a number, got {shown(fields[8])}") from None
        if not (optimal >= 0.0 and math.isfinite(optimal)):
            raise MapError(f"{path}:{i}: optimal length must be finite and >= 0, got {shown(fields[8])}")
        if width < 1 or height < 1:
            raise MapError(f"{path}:{i}: width and height must be positive, got {width} x {height}")
        for what, x, y in (("start", sx, sy), ("goal", gx, gy)):
            if not (0 <= x < width and 0 <= y < height):
                raise MapError(
                    f"{path}:{i}: {what} ({x}, {y}) lies outside the {width} x {height} map"
                )
        mantissa = fields[8].lower().split("e")[0]
        decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
        problems.append(ScenProblem(
            bucket, fields[1], width, height, movingai_to_cell(sx, sy, height),
            movingai_to_cell(gx, gy, height), optimal, decimals, i,
        ))
    return problems
