"""grid.components.label_components: scipy's labelling, in the contract its callers use."""

from __future__ import annotations

import networkx as nx
import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from grid.components import label_components


@given(arrays(bool, st.tuples(st.integers(1, 12), st.integers(1, 12))))
def test_labels_are_the_4_connected_regions_numbered_by_first_cell(blocked):
    labels, sizes = label_components(blocked)
    assert labels.dtype == sizes.dtype == np.int64 and labels.shape == blocked.shape
    assert np.all((labels == -1) == blocked)
    # the oracle: networkx's components of the 4-connected free cells
    g = nx.grid_2d_graph(*blocked.shape)
    g.remove_nodes_from(map(tuple, np.argwhere(blocked)))
    regions = sorted((sorted(c) for c in nx.connected_components(g)), key=lambda c: c[0])
    assert len(regions) == len(sizes)
    for k, cells in enumerate(regions):  # sorted by first cell in row-major order: index k
        assert sizes[k] == len(cells)
        assert {int(labels[cell]) for cell in cells} == {k}
