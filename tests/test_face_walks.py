"""The face walks of the free grid: a permutation of the directed edges whose cycles are the
faces, counted against Euler's formula for plane graphs."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from grid.components import label_components
from grid.face_walks import EDGE_DC, EDGE_DR, face_walks


@settings(max_examples=150, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 9), st.integers(1, 9)), elements=st.booleans()))
def test_walks_are_the_faces_of_the_plane_grid(blocked):
    h, w = blocked.shape
    walk, pos, length = face_walks(blocked)
    edges = [(r, c, d) for r in range(h) for c in range(w) for d in range(4)
             if not blocked[r, c] and 0 <= r + EDGE_DR[d] < h and 0 <= c + EDGE_DC[d] < w
             and not blocked[r + EDGE_DR[d], c + EDGE_DC[d]]]
    ids = {(r * w + c) * 4 + d for r, c, d in edges}
    assert set(np.flatnonzero(walk >= 0).tolist()) == ids
    n_walks = int((length > 0).sum())
    # every walk's positions are 0 .. length - 1, each once
    for f in range(n_walks):
        assert sorted(pos[walk == f].tolist()) == list(range(int(length[f])))
    # Euler, component by component: a connected plane graph with V vertices and E edges has
    # E - V + 2 faces, each with one boundary walk; an isolated cell has no walk
    _, sizes = label_components(blocked)
    isolated = int((sizes == 1).sum())
    v = int((~blocked).sum()) - isolated
    assert n_walks == len(edges) // 2 - v + 2 * (len(sizes) - isolated)
