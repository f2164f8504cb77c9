"""Cells and points: the one place where (row, col) cell indices and (x, y) points meet.

A map is ``blocked[row, col]`` of shape (H, W); cell (r, c) is the half-open unit square
x in [c, c+1), y in [r, r+1), row 0 at the bottom. A point (x, y) of [0, W] x [0, H] lies in
cell (floor(y), floor(x)), except that points on the top or right boundary (x == W or
y == H) belong to the last column or row. Cell centres are at +0.5.

Examples
--------
>>> cell_of(2.7, 0.3, 15, 15), cell_centre((0, 2))
((0, 2), (2.5, 0.5))
>>> cell_of(15.0, 15.0, 15, 15)
(14, 14)
"""

from __future__ import annotations

__all__ = ["Cell", "cell_of", "cell_centre"]

#: A cell index (row, col), numpy's order.
Cell = tuple[int, int]


def cell_of(x: float, y: float, width: int, height: int) -> Cell:
    """The cell (row, col) that holds the point (x, y) of [0, W] x [0, H].

    Raises
    ------
    ValueError
        If the point is not a finite point of the map (NaN included).
    """
    try:
        inside = 0.0 <= x <= width and 0.0 <= y <= height and width >= 1 and height >= 1
    except TypeError:
        inside = False
    if not inside:
        raise ValueError(f"cell_of: the point {(x, y)} is not a point of the map "
                         f"[0, {width}] x [0, {height}]")
    c = int(x)
    r = int(y)
    if c >= width:
        c = width - 1
    if r >= height:
        r = height - 1
    return r, c


def cell_centre(cell: Cell) -> tuple[float, float]:
    """The (x, y) centre of cell (row, col)."""
    return (cell[1] + 0.5, cell[0] + 0.5)
