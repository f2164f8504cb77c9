"""Connected free regions of a map (4-connected labelling).

Under 8-connected moves without corner cutting a diagonal move needs both orthogonal cells
free, so it can always be replaced by two orthogonal moves: the 4- and 8-connected regions
are the same, and one labelling serves both.

Examples
--------
>>> import numpy as np
>>> b = np.zeros((3, 3), bool); b[:, 1] = True
>>> labels, sizes = label_components(b)
>>> labels.tolist(), sizes.tolist()
([[0, -1, 1], [0, -1, 1], [0, -1, 1]], [3, 3])
"""

from __future__ import annotations

import numba
import numpy as np

from grid._checks import _map

__all__ = ["label_components"]


@numba.njit(cache=True)
def _label(blocked, labels, queue):
    h, w = blocked.shape
    sizes = np.zeros(h * w, dtype=np.int64)
    k = 0
    for r0 in range(h):
        for c0 in range(w):
            if blocked[r0, c0] or labels[r0, c0] >= 0:
                continue
            labels[r0, c0] = k
            queue[0] = r0 * w + c0
            head = 0
            tail = 1
            while head < tail:
                u = queue[head]
                head += 1
                r = u // w
                c = u % w
                for m in range(4):
                    rr = r + (1, 0, -1, 0)[m]
                    cc = c + (0, 1, 0, -1)[m]
                    if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc] and labels[rr, cc] < 0:
                        labels[rr, cc] = k
                        queue[tail] = rr * w + cc
                        tail += 1
            sizes[k] = tail
            k += 1
    return sizes[:k].copy()


def label_components(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Label the connected free regions: ``(labels, sizes)``.

    ``labels[r, c]`` is the region index (0, 1, ... in row-major order of first cells), -1 on
    blocked cells; ``sizes[k]`` the number of cells of region k.
    """
    blocked = _map(blocked, "label_components")
    labels = np.full(blocked.shape, -1, dtype=np.int64)
    queue = np.empty(max(blocked.size, 1), dtype=np.int64)
    sizes = _label(blocked, labels, queue)
    return labels, sizes
