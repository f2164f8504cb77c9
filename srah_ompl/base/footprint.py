"""Robot footprint: an exact disc robot of radius r over the unit-cell raster.

Validity (r > 0)
    A configuration (x, y) is valid iff the Euclidean distance from (x, y) to every blocked
    closed cell square is >= r, and the disc lies inside the map: r <= x <= W - r and
    r <= y <= H - r (the map border counts as an obstacle). Touching is allowed: a disc at
    distance exactly r from a square, or from the border, is valid (the *open* disc must be
    free). A motion p -> q is valid iff the disc swept along the closed segment is free: the
    distance from the segment to every blocked square is >= r, and both endpoints are valid
    (the shrunk map box [r, W - r] x [r, H - r] is convex, so the whole segment then keeps
    the disc inside the map). A zero-length motion is valid iff its point is.

    The tests are analytic, in floating point, never rasterised: squared point-to-box and
    segment-to-box distances are compared with r * r. The distance from a segment to an
    axis-aligned box is 0 if they intersect (separating-axis test on the two axes and the
    segment's normal); otherwise it is the least of the distances from the segment's
    endpoints to the box and from the box's four corners to the segment (two disjoint convex
    polygons are closest at a vertex of one of them). Only a tie within a few ulps of r can
    go either way by rounding.

    Only blocked cells that may lie within r of the segment are examined: for each row j
    that the segment's r-band reaches, the segment is clipped to the slab
    y in [j - r, j + 1 + r] and the columns within r of the clipped part are counted in
    O(1) with per-row prefix sums of the map; only rows with blocked cells in range are
    scanned cell by cell. A call costs O(``|dy|`` + r) when no obstacle is near, and the
    compiled kernels (:data:`point_entry`, :data:`segment_entry`) take flat arrays so the
    OMPL callbacks call them without numba's type dispatch. Set-up is a copy of the map and
    its row prefix sums (O(H W), well under a millisecond on 384 x 384), and a map change
    costs O(W) (the prefix sums of its row), applied in place so that callbacks holding the
    arrays see it at once.

Validity (r = 0)
    The point robot keeps the exact raster rules of :mod:`srah_ompl.base.raster`
    unchanged: a point is valid when it lies in the map and its (half-open) cell is free; a
    motion is :func:`~srah_ompl.base.raster.motion_valid` (a motion through the shared
    corner of two diagonally blocked cells is invalid). The two rules do not join
    continuously: at r = 0 a point on the edge of a free cell next to a blocked one is
    valid, at any r > 0 it is not.

Grid planners (:class:`GridFootprint`)
    With a robot radius r > 0 a grid planner plans on the cells whose centre is a valid
    disc configuration: a cell is blocked for planning iff its centre lies at distance < r
    from a blocked square or from the map border (a centre at distance exactly r is free,
    the tie rule of the disc above). The centre-to-square distance depends only on the
    offset between the cells, so each blocked cell blocks a fixed stencil of cells around
    it; a count per cell of the blocked cells whose stencil covers it makes every map change
    an O(stencil) update.

Connectivity (:meth:`DiscFootprint.connected`)
    Whether some path of valid motions joins two configurations.

    r = 0: two valid points are connected iff their cells are 4-connected among the free
    cells (:func:`grid.components.label_components`), except that a point sitting exactly
    on a pinch vertex (the lower-left corner of its own cell whose two diagonal neighbours
    (j - 1, i) and (j, i - 1) are blocked) is isolated: every motion from it contains the
    vertex. Why diagonal-only contact is impassable: a segment passing from a cell to a
    diagonal neighbour goes through their shared vertex v = (i, j). If it passes from the
    lower-left cell (j - 1, i - 1) to the upper-right (j, i), the corner rule makes it
    invalid unless one of (j - 1, i), (j, i - 1) is free, and then the two cells are
    4-connected through it. If it passes from (j - 1, i) to (j, i - 1), it traverses
    (j, i), which owns the vertex point, so that cell is free and 4-adjacent to both. So the
    traversed free cells of every valid motion form a 4-connected chain. Conversely, the
    segment between the centres of two 4-adjacent free cells traverses only those two, and
    any non-isolated point reaches its own cell's centre inside its (convex) cell.

    r > 0: the free configuration space is the box [r, W - r] x [r, H - r] minus the union
    of the blocked squares grown by r (rounded squares, open). It is closed, and it can
    hold passages of zero width (a door exactly 2r wide is passable, along its midline).
    It is computed with shapely: the union of the blocked squares (exact, integer
    coordinates) is buffered by r - :data:`CONNECT_EPS` with ``quad_segs`` =
    :data:`QUAD_SEGS` segments per quarter circle, and the components of the box minus it
    are the candidate components. Shapely's chords have their vertices on the circle, so
    the buffered obstacle lies inside the true one, by at most CONNECT_EPS plus the
    sagitta r (1 - cos(pi / (4 quad_segs))) (about 7.5e-5 r): the computed free space
    contains the true one, and the shrink by CONNECT_EPS gives zero-width passages a
    positive width, which polygons can represent. Hence a False answer is certain (up to
    shapely's floating-point robustness), and a True answer can be wrong only where the
    true free space is pinched shut by less than that margin (obstacles whose grown
    shapes overlap by less than it). The components are computed lazily once per map
    state (after :meth:`~DiscFootprint.apply_changes`, at the next query).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numba
import numpy as np
import shapely

from grid._checks import _grid
from grid.components import label_components
from grid.segments import point_free as _point_free
from grid.segments import row_prefix as _row_prefix
from grid.segments import segment_free as _segment_free
from srah_ompl.base import raster
from srah_ompl.base.geometry import cell_of
from srah_ompl.base.settings import Finite

__all__ = [
    "DiscFootprint",
    "GridFootprint",
    "check_radius",
    "point_entry",
    "segment_entry",
    "centre_blocked",
    "centre_blocked_window",
    "QUAD_SEGS",
    "CONNECT_EPS",
    "free_geometry",
    "blocked_geometry",
]

#: Segments per quarter circle of the rounded corners in :meth:`DiscFootprint.connected`.
QUAD_SEGS = 64

#: How much the obstacles are shrunk before the components are computed (module docs).
CONNECT_EPS = 1e-7


def check_radius(radius) -> float:
    """A robot radius as a float: finite and >= 0 (ValueError otherwise)."""
    return Finite()("robot_radius", radius)


# ------------------------------------------------------------------------------ kernels

@numba.njit(cache=True, nogil=True)
def _points_free(pts, blocked, prefix, width, height, radius):
    out = np.empty(pts.shape[0], dtype=np.bool_)
    for i in range(pts.shape[0]):
        out[i] = _point_free(pts[i, 0], pts[i, 1], blocked, prefix, width, height, radius)
    return out


@numba.njit(cache=True, nogil=True)
def _segments_free(a, b, blocked, prefix, width, height, radius):
    out = np.empty(a.shape[0], dtype=np.bool_)
    for i in range(a.shape[0]):
        out[i] = _segment_free(a[i, 0], a[i, 1], b[i, 0], b[i, 1], blocked, prefix, width,
                               height, radius)
    return out


@numba.njit(cache=True, nogil=True)
def _bump_prefix(prefix, width, r, c, delta):
    base = r * (width + 1)
    for k in range(c + 1, width + 1):
        prefix[base + k] += delta


_FLAT = numba.uint8[::1]
_PREFIX = numba.int32[::1]
_I = numba.int64
_F = numba.float64

#: Direct compiled entries for the OMPL callbacks: (x, y, flat, prefix, W, H, r) and
#: (x0, y0, x1, y1, flat, prefix, W, H, r) with ``flat`` C-contiguous uint8 and ``prefix``
#: C-contiguous int32 (as :class:`DiscFootprint` keeps them); no type dispatch.
point_entry = _point_free.compile((_F, _F, _FLAT, _PREFIX, _I, _I, _F))
segment_entry = _segment_free.compile((_F, _F, _F, _F, _FLAT, _PREFIX, _I, _I, _F))


# ------------------------------------------------------------------------------ disc

def _map_of(blocked, fn: str) -> np.ndarray:
    return _grid(blocked, fn, "blocked", "biu").astype(bool)


def _cells_of(cells, shape, fn: str) -> list[tuple[int, int]]:
    h, w = shape
    out = []
    for cell in cells:
        try:
            r, c = (int(v) for v in cell)
        except (TypeError, ValueError):
            raise TypeError(f"{fn}: cells must be (row, col) pairs, got {cell!r}") from None
        if not (0 <= r < h and 0 <= c < w):
            raise ValueError(f"{fn}: cells {cell!r} is outside the map of shape {shape}")
        out.append((r, c))
    return out


class DiscFootprint:
    """An exact disc robot of radius ``radius`` on a map (rules in the module docs).

    Parameters
    ----------
    blocked : (H, W) bool array
        The map; copied (updated only through :meth:`apply_changes`).
    radius : float
        Finite, >= 0; 0 is the point robot with the raster rules.

    Attributes
    ----------
    blocked : (H, W) bool array
        This object's copy of the map.
    flat : (H * W,) uint8 array
        The map flat in row-major order, updated in place by :meth:`apply_changes`.
    prefix : (H * (W + 1),) int32 array
        Per-row prefix sums of ``flat`` (row j's entries start at j * (W + 1)).
    """

    def __init__(self, blocked: np.ndarray, radius: float) -> None:
        self.radius = check_radius(radius)
        self.blocked = _map_of(blocked, "DiscFootprint").copy()
        self.height, self.width = self.blocked.shape
        self.flat = np.ascontiguousarray(self.blocked.ravel(), dtype=np.uint8)
        self.prefix = np.zeros(self.height * (self.width + 1), dtype=np.int32)
        _row_prefix(self.flat, self.prefix, self.width, self.height)
        self._components = None  # lazy connectivity of the current map state

    # -- single queries ---------------------------------------------------------------------

    def point_valid(self, x: float, y: float) -> bool:
        """Whether the configuration (x, y) is valid."""
        x = float(x)
        y = float(y)
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        if self.radius == 0.0:
            if not (0.0 <= x <= self.width and 0.0 <= y <= self.height):
                return False
            return not self.blocked[cell_of(x, y, self.width, self.height)]
        return bool(point_entry(x, y, self.flat, self.prefix, self.width, self.height,
                                self.radius))

    def segment_valid(self, p: tuple[float, float], q: tuple[float, float]) -> bool:
        """Whether the motion p -> q is valid (the disc swept along it is free)."""
        x0, y0, x1, y1 = float(p[0]), float(p[1]), float(q[0]), float(q[1])
        if not all(math.isfinite(v) for v in (x0, y0, x1, y1)):
            return False
        if self.radius == 0.0:
            return bool(raster.motion_valid_compiled(x0, y0, x1, y1, self.flat, self.width,
                                                     self.height))
        return bool(segment_entry(x0, y0, x1, y1, self.flat, self.prefix, self.width,
                                  self.height, self.radius))

    # -- batches ----------------------------------------------------------------------------

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        """Validity of every row of the (n, 2) array ``points`` of (x, y)."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        if self.radius == 0.0:
            return np.array([self.point_valid(x, y) for x, y in pts], dtype=bool)
        ok = np.isfinite(pts).all(axis=1)
        out = _points_free(np.where(ok[:, None], pts, -1.0), self.flat, self.prefix, self.width,
                           self.height, self.radius)
        return out & ok

    def segments_valid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Validity of every motion a[i] -> b[i] ((n, 2) arrays of (x, y))."""
        a = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, 2))
        b = np.ascontiguousarray(np.asarray(b, dtype=np.float64).reshape(-1, 2))
        if a.shape != b.shape:
            raise ValueError(f"segments_valid: a has shape {a.shape} but b has {b.shape}")
        if self.radius == 0.0:
            return raster.motions_valid(a, b, self.flat, self.width, self.height)
        ok = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
        a = np.where(ok[:, None], a, -1.0)
        b = np.where(ok[:, None], b, -1.0)
        return _segments_free(a, b, self.flat, self.prefix, self.width, self.height,
                              self.radius) & ok

    def path_valid(self, points: np.ndarray) -> bool:
        """Whether every point and every segment of the polyline ``points`` is valid."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(pts) == 0 or not self.points_valid(pts).all():
            return False
        return bool(len(pts) == 1 or self.segments_valid(pts[:-1], pts[1:]).all())

    # -- map changes ------------------------------------------------------------------------

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> None:
        """Take the state of ``cells`` from ``blocked`` (the current map): O(W) per cell."""
        cells = _cells_of(cells, self.blocked.shape, "DiscFootprint.apply_changes")
        w = self.width
        for r, c in cells:
            v = bool(blocked[r, c])
            if v == self.blocked[r, c]:
                continue
            self.blocked[r, c] = v
            self.flat[r * w + c] = v
            _bump_prefix(self.prefix, w, r, c, 1 if v else -1)
            self._components = None

    # -- connectivity -----------------------------------------------------------------------

    def connected(self, p: tuple[float, float], q: tuple[float, float]) -> bool:
        """Whether a path of valid motions joins the configurations p and q.

        False when either is invalid; True when p == q is valid. Exact for r = 0; for r > 0
        a False is certain and a True may be wrong only at pinches narrower than the
        chordal sagitta (module docs).
        """
        p = (float(p[0]), float(p[1]))
        q = (float(q[0]), float(q[1]))
        if not (self.point_valid(*p) and self.point_valid(*q)):
            return False
        if p == q:
            return True
        if self._components is None:
            self._components = self._build_components()
        if self.radius == 0.0:
            if self._isolated(p) or self._isolated(q):
                return False
            labels = self._components
            return bool(labels[cell_of(*p, self.width, self.height)]
                        == labels[cell_of(*q, self.width, self.height)])
        tree = self._components
        a = set(tree.query(shapely.Point(p), predicate="intersects").tolist())
        b = set(tree.query(shapely.Point(q), predicate="intersects").tolist())
        return bool(a & b)

    def free_space(self):
        """The free configuration space (r > 0) as a shapely geometry (module docs)."""
        if self.radius == 0.0:
            raise ValueError("free_space is for r > 0; at r = 0 use the free cells")
        return free_geometry(self.blocked, self.radius)

    def _isolated(self, p) -> bool:
        """r = 0: whether p sits on a pinch vertex (every motion from it is invalid)."""
        x, y = p
        i, j = int(x), int(y)
        return (x == i and y == j and 0 < i < self.width and 0 < j < self.height
                and bool(self.blocked[j - 1, i]) and bool(self.blocked[j, i - 1]))

    def _build_components(self):
        if self.radius == 0.0:
            return label_components(self.blocked)[0]
        free = free_geometry(self.blocked, self.radius, shrink=CONNECT_EPS)
        return shapely.STRtree(shapely.get_parts(free))


def blocked_geometry(blocked: np.ndarray):
    """The union of the blocked closed squares (exact: integer coordinates), from row runs."""
    blocked = np.asarray(blocked, dtype=bool)
    h, w = blocked.shape
    pad = np.zeros((h, w + 2), dtype=np.int8)
    pad[:, 1:-1] = blocked
    d = np.diff(pad, axis=1)
    rs, starts = np.nonzero(d == 1)
    _, ends = np.nonzero(d == -1)
    if rs.size == 0:
        return shapely.Polygon()
    boxes = shapely.box(starts, rs, ends, rs + 1)
    return shapely.union_all(boxes)


def free_geometry(blocked: np.ndarray, radius: float, quad_segs: int = QUAD_SEGS,
                  shrink: float = 0.0):
    """The free configuration space of a disc of ``radius`` > 0 as a shapely geometry: the
    map box shrunk by ``radius`` minus the blocked squares buffered by ``radius - shrink``
    (contains the true free space; see the module docs for the error)."""
    blocked = np.asarray(blocked, dtype=bool)
    h, w = blocked.shape
    lo = radius - shrink
    if 2 * lo > w or 2 * lo > h:
        return shapely.Polygon()
    inner = shapely.box(lo, lo, w - lo, h - lo)
    obstacles = blocked_geometry(blocked)
    if obstacles.is_empty:
        return inner
    grown = shapely.buffer(obstacles, lo, quad_segs=quad_segs)
    return shapely.difference(inner, grown)


# ------------------------------------------------------------------------------ grid

def _stencil(radius: float) -> np.ndarray:
    """Offsets (dr, dc) of the cells whose centre lies at distance < r from cell (0, 0)'s
    square (squared distance compared with r * r, as in the disc kernels)."""
    k = int(math.ceil(radius + 0.5))
    d = np.arange(-k, k + 1)
    gap = np.maximum(np.abs(d) - 0.5, 0.0)
    near = gap[:, None] ** 2 + gap[None, :] ** 2 < radius * radius
    dr, dc = np.nonzero(near)
    return np.stack([d[dr], d[dc]], axis=1).astype(np.int64)


@numba.njit(cache=True, nogil=True)
def _stamp(count, rows, cols, stencil, delta):
    h, w = count.shape
    for i in range(rows.shape[0]):
        r = rows[i]
        c = cols[i]
        for k in range(stencil.shape[0]):
            rr = r + stencil[k, 0]
            cc = c + stencil[k, 1]
            if 0 <= rr < h and 0 <= cc < w:
                count[rr, cc] += delta


@numba.njit(cache=True, nogil=True)
def _restamp(count, plan, border, r, c, stencil, delta):
    """Add ``delta`` to the counts around (r, c) and refresh ``plan`` there; returns the
    cells whose planning state changed, as a (k, 2) array."""
    h, w = count.shape
    out = np.empty((stencil.shape[0], 2), dtype=np.int64)
    k = 0
    for i in range(stencil.shape[0]):
        rr = r + stencil[i, 0]
        cc = c + stencil[i, 1]
        if 0 <= rr < h and 0 <= cc < w:
            count[rr, cc] += delta
            nv = count[rr, cc] > 0 or border[rr, cc]
            if nv != plan[rr, cc]:
                plan[rr, cc] = nv
                out[k, 0] = rr
                out[k, 1] = cc
                k += 1
    return out[:k]


def _border_mask(shape, radius: float) -> np.ndarray:
    """Cells whose centre lies at distance < r from the map border."""
    h, w = shape
    cx = np.arange(w) + 0.5
    cy = np.arange(h) + 0.5
    near_x = (cx < radius) | (w - cx < radius)
    near_y = (cy < radius) | (h - cy < radius)
    return near_y[:, None] | near_x[None, :]


class GridFootprint:
    """The cells a grid planner may use with a disc robot of radius r (module docs).

    ``blocked`` (the planning map) is True where the cell's centre lies at distance < r from
    a blocked square or from the map border; for r = 0 it is the map itself. Kept up to date
    by :meth:`apply_changes` in O(stencil) per changed cell.
    """

    def __init__(self, blocked: np.ndarray, radius: float) -> None:
        self.radius = check_radius(radius)
        self.map = _map_of(blocked, "GridFootprint").copy()
        if self.radius == 0.0:
            self.blocked = self.map.copy()
            return
        self._stencil = _stencil(self.radius)
        self._count = np.zeros(self.map.shape, dtype=np.int32)
        rows, cols = np.nonzero(self.map)
        _stamp(self._count, rows.astype(np.int64), cols.astype(np.int64), self._stencil, 1)
        self._border = _border_mask(self.map.shape, self.radius)
        self.blocked = (self._count > 0) | self._border

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> list[tuple[int, int]]:
        """Take ``cells`` from the current map ``blocked``; return the planning cells whose
        state changed."""
        cells = _cells_of(cells, self.map.shape, "GridFootprint.apply_changes")
        changed: set[tuple[int, int]] = set()
        for r, c in cells:
            v = bool(blocked[r, c])
            if v == self.map[r, c]:
                continue
            self.map[r, c] = v
            if self.radius == 0.0:
                self.blocked[r, c] = v
                changed.add((r, c))
                continue
            moved = _restamp(self._count, self.blocked, self._border, r, c, self._stencil,
                             1 if v else -1)
            changed.update(zip(moved[:, 0].tolist(), moved[:, 1].tolist()))
        return sorted(changed)


def centre_blocked(blocked: np.ndarray, radius: float) -> np.ndarray:
    """The planning map of a grid planner with a disc robot (see :class:`GridFootprint`)."""
    return GridFootprint(blocked, radius).blocked


def centre_blocked_window(blocked: np.ndarray, radius: float, rows: tuple[int, int],
                          cols: tuple[int, int]) -> np.ndarray:
    """``centre_blocked(blocked, radius)[r0:r1, c0:c1]`` for ``rows = (r0, r1)`` and
    ``cols = (c0, c1)`` (clipped to the map), computed from the cells near the window only.

    Examples
    --------
    >>> b = np.zeros((9, 9), bool); b[4, 4] = True
    >>> np.array_equal(centre_blocked_window(b, 1.5, (2, 7), (0, 9)), centre_blocked(b, 1.5)[2:7])
    True
    """
    radius = check_radius(radius)
    h, w = np.shape(blocked)
    r0, r1 = max(rows[0], 0), min(rows[1], h)
    c0, c1 = max(cols[0], 0), min(cols[1], w)
    if radius == 0.0:
        return np.array(blocked[r0:r1, c0:c1], dtype=bool)
    stencil = _stencil(radius)
    k = int(np.abs(stencil).max()) if stencil.size else 0
    pr0, pr1, pc0, pc1 = max(r0 - k, 0), min(r1 + k, h), max(c0 - k, 0), min(c1 + k, w)
    count = np.zeros((pr1 - pr0, pc1 - pc0), dtype=np.int32)
    rr, cc = np.nonzero(np.asarray(blocked[pr0:pr1, pc0:pc1], dtype=bool))
    _stamp(count, rr.astype(np.int64), cc.astype(np.int64), stencil, 1)
    inner = count[r0 - pr0:r1 - pr0, c0 - pc0:c1 - pc0] > 0
    return inner | _border_mask((h, w), radius)[r0:r1, c0:c1]
