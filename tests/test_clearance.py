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
