"""How an agent moves along a plan: one grid move per step, or 1.0 unit of arc per step."""

from __future__ import annotations

import math

import numpy as np

from srah_ompl.base.planner import PlannedPath
from srah_ompl.base.raster import segment_valid

__all__ = ["CellCursor", "PolylineCursor", "make_cursor", "STEP_LENGTH"]

#: Arc length a continuous agent covers in one time step.
STEP_LENGTH = 1.0


class CellCursor:
    """Position along a path of grid cells; the next step is the next cell."""

    def __init__(self, cells: np.ndarray) -> None:
        self._cells = [(int(r), int(c)) for r, c in cells]
        self._i = 0

    def next_blocked(self, blocked: np.ndarray) -> bool:
        """Whether the cell of the next move is blocked (False at the end of the path)."""
        if self._i + 1 >= len(self._cells):
            return False
        return bool(blocked[self._cells[self._i + 1]])

    def advance(self) -> list[tuple[float, float]]:
        """Make the next move; return the points it passes, from the old to the new centre."""
        r0, c0 = self._cells[self._i]
        self._i = min(self._i + 1, len(self._cells) - 1)
        r1, c1 = self._cells[self._i]
        return [(c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)]


class PolylineCursor:
    """Position along continuous waypoints; a step covers STEP_LENGTH of arc length."""

    def __init__(self, points: np.ndarray, segment_valid) -> None:
        self._pts = [(float(x), float(y)) for x, y in points]
        self._seg = 0  # index of the waypoint the current position follows
        self._pos = self._pts[0]
        self._segment_valid = segment_valid

    def _stretch(self) -> tuple[list[tuple[float, float]], int]:
        """The points the next step passes through, and the segment index where it ends."""
        pts = [self._pos]
        left = STEP_LENGTH
        seg, pos = self._seg, self._pos
        while seg + 1 < len(self._pts):
            nxt = self._pts[seg + 1]
            d = math.hypot(nxt[0] - pos[0], nxt[1] - pos[1])
            if d > left:
                f = left / d
                pts.append((pos[0] + f * (nxt[0] - pos[0]), pos[1] + f * (nxt[1] - pos[1])))
                return pts, seg
            left -= d
            pos = nxt
            pts.append(nxt)
            seg += 1
        return pts, seg

    def next_blocked(self, blocked: np.ndarray) -> bool:
        """Whether the stretch of path covered by the next step crosses a blocked cell."""
        pts, _ = self._stretch()
        return any(not self._segment_valid(blocked, p, q) for p, q in zip(pts, pts[1:]) if p != q)

    def advance(self) -> list[tuple[float, float]]:
        """Cover the next stretch; return the points it passes, from the old position on."""
        pts, seg = self._stretch()
        self._seg, self._pos = seg, pts[-1]
        return pts


def make_cursor(path: PlannedPath, pos: tuple[float, float]):
    """A cursor for ``path``, which starts where the agent stands."""
    if path.cells is not None:
        return CellCursor(path.cells)
    return PolylineCursor(path.points, segment_valid)
