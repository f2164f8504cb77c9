"""How an agent moves along a plan: one grid move per step, or 1.0 unit of arc per step (the
paper's protocol), or a given speed."""

from __future__ import annotations

import math

import numpy as np

from srah_ompl.base.planner import PlannedPath
from srah_ompl.base.raster import segment_valid

__all__ = ["CellCursor", "PolylineCursor", "make_cursor", "STEP_LENGTH"]

#: Arc length a continuous agent covers in one time step.
STEP_LENGTH = 1.0


class CellCursor:
    """Position along a path of grid cells; a step is the next ``moves`` cells (1: the
    paper's one move per step)."""

    def __init__(self, cells: np.ndarray, moves: int = 1) -> None:
        self._cells = [(int(r), int(c)) for r, c in cells]
        self._i = 0
        self._moves = moves

    def next_blocked(self, blocked: np.ndarray) -> bool:
        """Whether a cell of the next step is blocked (False at the end of the path)."""
        if self._moves == 1:
            if self._i + 1 >= len(self._cells):
                return False
            return bool(blocked[self._cells[self._i + 1]])
        return any(blocked[c] for c in self._cells[self._i + 1:self._i + 1 + self._moves])

    def advance(self) -> list[tuple[float, float]]:
        """Make the next step; return the cell centres it passes, from the old position on."""
        if self._moves == 1:
            r0, c0 = self._cells[self._i]
            self._i = min(self._i + 1, len(self._cells) - 1)
            r1, c1 = self._cells[self._i]
            return [(c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)]
        end = min(self._i + self._moves, len(self._cells) - 1)
        pts = [(c + 0.5, r + 0.5) for r, c in self._cells[self._i:end + 1]]
        self._i = end
        return pts if len(pts) > 1 else pts * 2


class PolylineCursor:
    """Position along continuous waypoints; a step covers STEP_LENGTH of arc length."""

    def __init__(self, points: np.ndarray, segment_valid, step: float = STEP_LENGTH) -> None:
        self._pts = [(float(x), float(y)) for x, y in points]
        self._seg = 0  # index of the waypoint the current position follows
        self._pos = self._pts[0]
        self._segment_valid = segment_valid
        self._step = step

    def _stretch(self) -> tuple[list[tuple[float, float]], int]:
        """The points the next step passes through, and the segment index where it ends."""
        pts = [self._pos]
        left = self._step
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


def make_cursor(path: PlannedPath, pos: tuple[float, float], speed: float | None = None,
                valid=segment_valid):
    """A cursor for ``path``, which starts where the agent stands: ``speed`` cells per step
    (None: one grid move, STEP_LENGTH of arc); ``valid(blocked, p, q)`` decides whether a
    continuous stretch is free (the point robot's rule by default)."""
    if path.cells is not None:
        return CellCursor(path.cells, 1 if speed is None else max(1, int(round(speed))))
    return PolylineCursor(path.points, valid, STEP_LENGTH if speed is None else speed)
