"""The event field is a pure, uniform, counter-based function."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from srah_ompl.sim.events import cell_u, event_u, step_key

ints = st.integers(min_value=0, max_value=2**40)


@given(ints, st.integers(0, 10_000), st.integers(0, 1000), st.integers(0, 1000))
def test_event_field_is_a_pure_function_in_unit_interval(seed, t, row, col):
    u = event_u(seed, t, row, col)
    assert 0.0 <= u < 1.0
    assert u == event_u(seed, t, row, col)
    assert u == cell_u(step_key(seed, t), row, col)


def test_event_field_is_uniform_and_uncorrelated_across_arguments():
    u = np.array([event_u(s, t, r, c) for s in range(4) for t in range(25)
                  for r in range(10) for c in range(10)])
    assert abs(u.mean() - 0.5) < 0.01
    assert abs((u < 0.06).mean() - 0.06) < 0.01
    counts, _ = np.histogram(u, bins=10, range=(0, 1))
    chi2 = ((counts - u.size / 10) ** 2 / (u.size / 10)).sum()
    assert chi2 < 27.9  # 99.9% quantile of chi-square with 9 degrees of freedom
    grid = u.reshape(4, 25, 10, 10)
    # neighbouring cells, times and seeds are not correlated
    for a, b in ((grid[..., :-1], grid[..., 1:]), (grid[:, :-1], grid[:, 1:]), (grid[:-1], grid[1:])):
        assert abs(np.corrcoef(a.ravel(), b.ravel())[0, 1]) < 0.05


def test_swapping_row_and_column_changes_the_draw():
    assert event_u(1, 2, 3, 4) != event_u(1, 2, 4, 3)
    assert event_u(1, 2, 3, 4) != event_u(2, 1, 3, 4)
