"""Robot radius: inflate the blocked cells by r and rasterise the result conservatively.

A disc robot of radius r centred at x collides with a blocked cell when the disc meets the
cell's closed square, i.e. when x lies in the square grown by r (the Minkowski sum). The
inflated obstacle set is the union of the blocked squares each buffered by r with shapely.
Shapely approximates the rounded corners by chords; the buffer distance is enlarged to
r / cos(pi / (4 * quad_segs)) so that the polygon circumscribes the true rounded square and
contains it.

The inflated set is then rasterised on a grid ``factor`` times finer than the map (fine cell
(R, C) is the square [C/k, (C+1)/k) x [R/k, (R+1)/k)): a fine cell is blocked when the
inflated polygon intersects or touches its closed square (``shapely.intersects``). So a
configuration that collides always lies in a blocked fine cell: the approximation is
conservative (never declares a colliding configuration free), and it over-blocks by at most
one fine cell's diagonal. A motion that is valid on the fine raster (see
:mod:`srah_ompl.base.raster`, with coordinates scaled by ``factor``) is collision-free for the
disc. Optionally the map border counts as an obstacle too (``border=True``: the disc must
stay inside the map).

Map changes are applied incrementally by :func:`update_inflation`, which recomputes only the
fine cells within reach of the changed cells; the result equals a full :func:`inflate`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import shapely

__all__ = ["inflate", "inflated_geometry", "update_inflation", "buffer_distance"]


def buffer_distance(radius: float, quad_segs: int = 16) -> float:
    """The shapely buffer distance whose chordal approximation contains the true r-buffer."""
    return float(radius) / math.cos(math.pi / (4 * quad_segs))


def _cell_boxes(rows: np.ndarray, cols: np.ndarray, scale: float = 1.0) -> np.ndarray:
    return shapely.box(cols * scale, rows * scale, (cols + 1) * scale, (rows + 1) * scale)


def inflated_geometry(
    blocked: np.ndarray,
    radius: float,
    *,
    border: bool = False,
    quad_segs: int = 16,
    window: tuple[int, int, int, int] | None = None,
):
    """The union of the blocked cells buffered by ``radius`` (a shapely geometry).

    ``window`` = (r0, r1, c0, c1) restricts the blocked cells used to rows r0..r1-1 and
    columns c0..c1-1 (for local updates). With ``border`` the band of width ``radius``
    inside the map boundary is added.
    """
    blocked = np.asarray(blocked, dtype=bool)
    h, w = blocked.shape
    r0, r1, c0, c1 = window if window is not None else (0, h, 0, w)
    rows, cols = np.nonzero(blocked[r0:r1, c0:c1])
    parts = []
    if rows.size:
        boxes = _cell_boxes(rows + r0, cols + c0)
        parts.append(shapely.union_all(shapely.buffer(boxes, buffer_distance(radius, quad_segs),
                                                      quad_segs=quad_segs)))
    if border:
        outer = shapely.box(0, 0, w, h)
        if radius * 2 < min(w, h):
            parts.append(outer.difference(shapely.box(radius, radius, w - radius, h - radius)))
        else:
            parts.append(outer)
    if not parts:
        return shapely.Polygon()
    return shapely.union_all(parts)


def _rasterise(geom, rows: np.ndarray, cols: np.ndarray, factor: int) -> np.ndarray:
    if geom.is_empty or rows.size == 0:
        return np.zeros(rows.shape, dtype=bool)
    shapely.prepare(geom)
    return shapely.intersects(geom, _cell_boxes(rows, cols, 1.0 / factor))


def inflate(
    blocked: np.ndarray,
    radius: float,
    factor: int = 1,
    *,
    border: bool = False,
    quad_segs: int = 16,
) -> tuple[np.ndarray, int]:
    """Blocked cells grown by a robot radius, rasterised at ``factor`` times the resolution.

    Returns ``(fine_blocked, factor)`` where ``fine_blocked`` has shape (H*factor, W*factor)
    and is True wherever the inflated obstacles touch the fine cell (conservative).

    Raises
    ------
    ValueError
        If ``radius`` is not positive or ``factor`` is not a positive integer.
    """
    if not radius > 0:
        raise ValueError(f"robot radius must be > 0, got {radius!r}")
    if int(factor) != factor or factor < 1:
        raise ValueError(f"inflation factor must be a positive integer, got {factor!r}")
    factor = int(factor)
    blocked = np.asarray(blocked, dtype=bool)
    h, w = blocked.shape
    geom = inflated_geometry(blocked, radius, border=border, quad_segs=quad_segs)
    rr, cc = np.divmod(np.arange(h * factor * w * factor), w * factor)
    fine = _rasterise(geom, rr, cc, factor).reshape(h * factor, w * factor)
    return fine, factor


def update_inflation(
    fine: np.ndarray,
    blocked: np.ndarray,
    cells: Iterable[tuple[int, int]],
    radius: float,
    factor: int,
    *,
    border: bool = False,
    quad_segs: int = 16,
) -> list[tuple[int, int]]:
    """Update ``fine`` in place after ``cells`` of ``blocked`` changed (blocked or freed).

    Recomputes every fine cell within reach (the buffer distance) of a changed cell from the
    blocked cells that can reach it; returns the fine cells whose state changed.
    """
    blocked = np.asarray(blocked, dtype=bool)
    h, w = blocked.shape
    reach = buffer_distance(radius, quad_segs)
    pad = int(math.ceil(reach)) + 1
    changed: list[tuple[int, int]] = []
    for r, c in set(map(tuple, cells)):
        # Fine cells whose squares come within `reach` of cell (r, c).
        fr0 = max(int(math.floor((r - reach) * factor)), 0)
        fr1 = min(int(math.ceil((r + 1 + reach) * factor)) + 1, h * factor)
        fc0 = max(int(math.floor((c - reach) * factor)), 0)
        fc1 = min(int(math.ceil((c + 1 + reach) * factor)) + 1, w * factor)
        window = (max(r - 2 * pad, 0), min(r + 2 * pad + 1, h), max(c - 2 * pad, 0), min(c + 2 * pad + 1, w))
        geom = inflated_geometry(blocked, radius, border=border, quad_segs=quad_segs, window=window)
        rr, cc = np.divmod(np.arange((fr1 - fr0) * (fc1 - fc0)), fc1 - fc0)
        rr += fr0
        cc += fc0
        new = _rasterise(geom, rr, cc, factor)
        old = fine[rr, cc]
        diff = np.nonzero(new != old)[0]
        fine[rr, cc] = new
        changed.extend(zip(rr[diff].tolist(), cc[diff].tolist()))
    return changed
