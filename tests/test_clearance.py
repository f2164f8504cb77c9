"""Clearance equals shapely's exact distance from the segment to the blocked squares."""

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from srah_ompl.base.clearance import CLEARANCE_CAP, segment_clearance

coord = st.floats(min_value=0.0, max_value=8.0, allow_nan=False)


@pytest.mark.filterwarnings("ignore:divide by zero")  # shapely on near-degenerate segments
@given(st.integers(0, 10_000), coord, coord, coord, coord)
def test_clearance_equals_shapely_distance_to_blocked_cells(seed, x0, y0, x1, y1):
    blocked = np.random.default_rng(seed).random((8, 8)) < 0.1
    seg = shapely.LineString([(x0, y0), (x1, y1)]) if (x0, y0) != (x1, y1) else shapely.Point(x0, y0)
    rows, cols = np.nonzero(blocked)
    boxes = shapely.box(cols, rows, cols + 1.0, rows + 1.0)
    expected = min([CLEARANCE_CAP] + [float(d) for d in shapely.distance(seg, boxes)])
    # a segment that enters a blocked cell has distance 0; ours is exact only for valid motions
    if expected > 0:
        assert abs(segment_clearance(blocked, (x0, y0), (x1, y1)) - expected) < 1e-9


def _every_square(blocked, x0, y0, x1, y1, cap):
    """The minimum over every blocked square of the box, in row order, with no square passed
    by: the number the pruned search must give bit for bit."""
    from srah_ompl.base.clearance import _point_box, _point_segment
    best = cap
    for r, c in zip(*np.nonzero(blocked)):
        bx, by = float(c), float(r)
        if not (min(x0, x1) - cap < bx + 1 and bx <= max(x0, x1) + cap
                and min(y0, y1) - cap < by + 1 and by <= max(y0, y1) + cap):
            continue  # outside the search box (a square there is farther than the cap)
        d = min(_point_box(x0, y0, bx, by), _point_box(x1, y1, bx, by))
        for k in range(4):
            d = min(d, _point_segment(bx + (k & 1), by + (k >> 1), x0, y0, x1, y1))
        best = min(best, d)
    return best


@given(st.integers(0, 10_000), st.floats(0.0, 0.5), st.integers(1, 30), st.integers(1, 30),
       st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.integers(-1, 1), st.integers(-1, 1),
       st.sampled_from([CLEARANCE_CAP, 2.0, 0.5, 0.0]) | st.floats(0.0, 6.0))
def test_pruned_search_is_the_minimum_over_every_square_bit_for_bit(
        seed, density, h, w, u, v, dr, dc, cap):
    blocked = np.random.default_rng(seed).random((h, w)) < density
    r0, c0 = int(u * (h - 1)), int(v * (w - 1))
    r1, c1 = min(max(r0 + dr, 0), h - 1), min(max(c0 + dc, 0), w - 1)
    p, q = (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)  # a grid move, as the engine makes
    assert segment_clearance(blocked, p, q, cap) == _every_square(blocked, *p, *q, cap)
