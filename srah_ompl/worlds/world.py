"""Worlds: a map in its frame, a start and a goal region; the paper's random maps."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from srah_ompl.base.geometry import UNIT_FRAME, Cell, MapFrame, cell_centre, cell_of
from srah_ompl.base.limits import MAX_MAP_SIDE, as_real, shown
from srah_ompl.base.planner import YAW_TOLERANCE, GoalRegion
from srah_ompl.base.settings import Positive

__all__ = ["GridMap", "World", "random_world", "maze", "MAX_SIZE"]

#: The largest side of a random map: 20,000 x 20,000 cells take about 20 GB while planning.
MAX_SIZE = MAX_MAP_SIDE


@dataclass(frozen=True)
class GridMap:
    """An occupancy map ``blocked[row, col]`` (row 0 at the bottom) placed in its map frame.

    ``source`` names where it came from (a file path, or "" for a generated map).
    """

    blocked: np.ndarray
    frame: MapFrame = UNIT_FRAME
    source: str = ""

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """((x_min, x_max), (y_min, y_max)) of the map's corners in the map frame."""
        h, w = self.blocked.shape
        x, y = self.frame.to_map(np.array([0.0, w, w, 0.0]), np.array([0.0, 0.0, h, h]))
        return (float(x.min()), float(x.max())), (float(y.min()), float(y.max()))


def _point(name: str, p) -> tuple[float, float]:
    try:
        x, y = p
    except (TypeError, ValueError):
        x = y = None
    x, y = as_real(x), as_real(y)
    if x is None or y is None:
        raise ValueError(f"{name} must be a point (x, y) of two numbers, got {shown(p)}")
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{name} must be a finite point (x, y), got {shown(p)}")
    return x, y


def _pose(name: str, p) -> tuple[tuple[float, float], float | None]:
    """A point (x, y) or a pose (x, y, yaw): the point and the yaw (None without one)."""
    try:
        n = len(p)
    except TypeError:
        n = 0
    if n != 3:
        try:
            return _point(name, p), None
        except ValueError:
            raise ValueError(f"{name} must be a point (x, y) or a pose (x, y, yaw) of finite "
                             f"numbers, got {p!r}") from None
    try:
        x, y, yaw = (float(v) for v in p)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pose (x, y, yaw) of three numbers, got {p!r}") from None
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise ValueError(f"{name} must be a finite pose (x, y, yaw), got {p!r}")
    return (x, y), yaw


def _yaw(name: str, v) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{name} must be a finite angle in radians or None, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class World:
    """A static map with a start point and a goal region, in the map frame.

    ``start`` and ``goal`` are points (x, y) in the map frame (metres for a ROS map, cells
    for random and Moving AI maps, where the frame is :data:`UNIT_FRAME`). ``goal_radius``
    (map units) makes the goal region the disc around ``goal``; None (the paper's reading)
    makes it the whole cell that holds ``goal``. Grid planners snap both to their cells.
    Use :meth:`from_cells` to give cells instead.

    Either may be a pose (x, y, yaw) instead, yaw in radians in the map frame: the yaw is
    then kept in ``start_yaw`` / ``goal_yaw`` and the point in ``start`` / ``goal``. A goal
    yaw is reached within ``goal_yaw_tolerance`` radians (default 0.1). Without a yaw a
    point keeps its meaning: any heading will do.

    Examples
    --------
    >>> import numpy as np
    >>> w = World(np.zeros((3, 3), bool), start=(0.5, 0.5), goal=(2.2, 2.7), goal_radius=0.3)
    >>> w.start_cell, w.goal_cell, w.goal_region.radius
    ((0, 0), (2, 2), 0.3)
    >>> World.from_cells(np.zeros((3, 3), bool), (0, 0), (2, 2)).goal
    (2.5, 2.5)
    >>> v = World(np.zeros((3, 3), bool), start=(0.5, 0.5, 1.0), goal=(2.5, 2.5))
    >>> v.start, v.start_yaw, v.goal_yaw, v.goal_region.yaw
    ((0.5, 0.5), 1.0, None, None)
    """

    blocked: np.ndarray
    start: tuple[float, float]
    goal: tuple[float, float]
    goal_radius: float | None = None
    frame: MapFrame = UNIT_FRAME
    start_yaw: float | None = None
    goal_yaw: float | None = None
    goal_yaw_tolerance: float = 0.1
    _raster_points: tuple = field(default=(), init=False, repr=False, compare=False)
    _goal_region: GoalRegion | None = field(default=None, init=False, repr=False,
                                            compare=False)

    def __post_init__(self) -> None:
        b = self.blocked
        if not isinstance(b, np.ndarray):
            raise TypeError(f"blocked must be a 2-D numpy array of booleans, got "
                            f"{type(b).__name__}")
        if b.ndim != 2 or 0 in b.shape:
            raise ValueError(f"blocked must be a non-empty 2-D array (rows, cols), got shape "
                             f"{b.shape}")
        if b.dtype != bool:
            if b.dtype.kind not in "biuf" or not np.isin(b, (0, 1)).all():
                raise ValueError(f"blocked must hold booleans (or 0 and 1), got dtype {b.dtype}")
            object.__setattr__(self, "blocked", b.astype(bool))
        if not isinstance(self.frame, MapFrame):
            raise TypeError(f"frame must be a MapFrame, got {type(self.frame).__name__}")
        for name in ("start", "goal"):
            point, yaw = _pose(name, getattr(self, name))
            own = _yaw(f"{name}_yaw", getattr(self, f"{name}_yaw"))
            if yaw is not None and own is not None and yaw != own:
                raise ValueError(f"{name} is the pose {getattr(self, name)!r} but {name}_yaw "
                                 f"is {own!r}: give the yaw once")
            object.__setattr__(self, name, point)
            object.__setattr__(self, f"{name}_yaw", yaw if yaw is not None else own)
        YAW_TOLERANCE("goal_yaw_tolerance", self.goal_yaw_tolerance)  # kept as given
        object.__setattr__(self, "_raster_points", (self.frame.to_raster(*self.start),
                                                    self.frame.to_raster(*self.goal)))
        r = self.goal_radius
        if r is not None:
            object.__setattr__(self, "goal_radius", Positive()("goal_radius", r))
        h, w = self.blocked.shape
        for name in ("start", "goal"):
            u, v = self._raster(name)
            if not (0.0 <= u <= w and 0.0 <= v <= h):
                (x0, x1), (y0, y1) = GridMap(self.blocked, self.frame).bounds()
                raise ValueError(f"{name} {getattr(self, name)} is outside the map "
                                 f"(x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}])")
            cell = cell_of(u, v, w, h)
            if self.blocked[cell]:
                raise ValueError(f"{name} {getattr(self, name)} lies in the blocked cell "
                                 f"(row, col) = {cell}")
        object.__setattr__(self, "_goal_region", self._region())  # asked for at every trial
        if self.goal_region.contains(self.start_raster, self.start_cell):
            raise ValueError(f"start {self.start} is already in the goal region")

    @classmethod
    def from_cells(cls, blocked: np.ndarray, start_cell: Cell, goal_cell: Cell, *,
                   goal_radius: float | None = None, frame: MapFrame = UNIT_FRAME) -> World:
        """The world whose start and goal are the centres of two cells (row, col)."""
        h, w = np.shape(blocked)
        for name, (r, c) in (("start_cell", start_cell), ("goal_cell", goal_cell)):
            if not (0 <= r < h and 0 <= c < w):
                raise ValueError(f"{name} {(r, c)} is outside the {h}x{w} map")
        start = frame.to_map(*cell_centre(start_cell))
        goal = frame.to_map(*cell_centre(goal_cell))
        return cls(blocked, start, goal, goal_radius, frame)

    def _raster(self, name: str) -> tuple[float, float]:
        return self._raster_points[0 if name == "start" else 1]

    @property
    def map(self) -> GridMap:
        return GridMap(self.blocked, self.frame)

    @property
    def start_raster(self) -> tuple[float, float]:
        """The start in raster units (cells)."""
        return self._raster("start")

    @property
    def goal_raster(self) -> tuple[float, float]:
        return self._raster("goal")

    @property
    def start_cell(self) -> Cell:
        h, w = self.blocked.shape
        return cell_of(*self.start_raster, w, h)

    @property
    def goal_cell(self) -> Cell:
        h, w = self.blocked.shape
        return cell_of(*self.goal_raster, w, h)

    def yaw_to_raster(self, yaw: float | None) -> float | None:
        """A map-frame yaw as a yaw in raster axes (the frame's own rotation taken off)."""
        return None if yaw is None else yaw - self.frame.origin[2]

    @property
    def start_pose_raster(self) -> tuple[float, ...]:
        """The start in raster units, (u, v) or (u, v, yaw) with a start yaw."""
        yaw = self.yaw_to_raster(self.start_yaw)
        return self.start_raster if yaw is None else (*self.start_raster, yaw)

    @property
    def goal_region(self) -> GoalRegion:
        """The goal region in raster units, as planners and the trial engine use it."""
        return self._goal_region

    def _region(self) -> GoalRegion:
        radius = None if self.goal_radius is None else self.frame.length_to_raster(self.goal_radius)
        region = GoalRegion.around(self.goal_raster, self.blocked.shape, radius)
        if self.goal_yaw is None:
            return region
        return replace(region, yaw=self.yaw_to_raster(self.goal_yaw),
                       yaw_tolerance=float(self.goal_yaw_tolerance))


def random_world(
    size: int,
    density: float,
    seed: int,
    *,
    obstacles: str = "bernoulli",
    start: tuple[float, float] | None = None,
    goal: tuple[float, float] | None = None,
    goal_radius: float | None = None,
) -> World:
    """The paper's random world: an N x N map with static obstacles drawn from ``seed``.

    ``obstacles="bernoulli"`` (default) blocks each cell independently with probability
    ``density`` (the paper's "placed uniformly at random with density rho"), drawn as
    ``np.random.default_rng(seed).random((N, N)) < density``; ``"exact"`` blocks exactly
    ``round(density * (N * N - 2))`` cells chosen uniformly among the cells other than the
    start's and the goal's. ``start`` and ``goal`` are points (one unit per cell; default the
    centres of cells (0, 0) and (N-1, N-1)); their cells are then made free.

    Examples
    --------
    >>> w = random_world(15, 0.2, seed=7)
    >>> w.blocked.shape, w.start, w.goal, w.goal_cell
    ((15, 15), (0.5, 0.5), (14.5, 14.5), (14, 14))
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 2:
        raise ValueError(f"size must be an integer >= 2, got {size!r}")
    if size > MAX_SIZE:
        raise ValueError(f"size {size} is too large: an N x N map needs about N^2 x 50 bytes "
                         f"while planning ({size * size * 50 / 2**30:.1f} GiB); the limit is "
                         f"{MAX_SIZE}")
    if not (isinstance(density, (int, float)) and 0.0 <= density < 1.0):
        raise ValueError(f"density must be in [0, 1), got {density!r}")
    start = (0.5, 0.5) if start is None else _point("start", start)
    goal = (size - 0.5, size - 0.5) if goal is None else _point("goal", goal)
    ends = [cell_of(*p, size, size) for p in (start, goal)
            if 0 <= p[0] <= size and 0 <= p[1] <= size]
    rng = np.random.default_rng(seed)
    if obstacles == "bernoulli":
        blocked = rng.random((size, size)) < density
    elif obstacles == "exact":
        blocked = np.zeros((size, size), dtype=bool)
        others = np.array(
            [r * size + c for r in range(size) for c in range(size) if (r, c) not in ends]
        )
        k = int(round(density * others.size))
        blocked.flat[rng.choice(others, size=k, replace=False)] = True
    else:
        raise ValueError(f"obstacles must be 'bernoulli' or 'exact', got {obstacles!r}")
    for cell in ends:
        blocked[cell] = False
    return World(blocked, start, goal, goal_radius)


def maze(cells: int, seed: int = 0) -> np.ndarray:
    """A perfect maze (a random spanning tree by iterative depth-first search) as
    ``blocked`` on a (2 cells + 1)^2 grid: corridors one cell wide, no 2 x 2 free block, so
    no diagonal move is possible without corner cutting.

    Examples
    --------
    >>> b = maze(3, seed=1)
    >>> b.shape, int((~b).sum())  # 9 rooms joined by 8 passages
    ((7, 7), 17)
    """
    side = 2 * cells + 1
    blocked = np.ones((side, side), bool)
    rng = np.random.default_rng(seed)
    seen = np.zeros((cells, cells), bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    blocked[1, 1] = False
    while stack:
        r, c = stack[-1]
        options = [(r + dr, c + dc) for dr, dc in ((1, 0), (0, 1), (-1, 0), (0, -1))
                   if 0 <= r + dr < cells and 0 <= c + dc < cells and not seen[r + dr, c + dc]]
        if not options:
            stack.pop()
            continue
        nr, nc = options[int(rng.integers(len(options)))]
        seen[nr, nc] = True
        blocked[2 * nr + 1, 2 * nc + 1] = False
        blocked[r + nr + 1, c + nc + 1] = False
        stack.append((nr, nc))
    return blocked
