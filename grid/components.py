"""Connected free regions of a map (4-connected labelling, by scipy.ndimage).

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

import numpy as np
from scipy import ndimage

from grid._checks import _map

__all__ = ["label_components"]


def label_components(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Label the connected free regions: ``(labels, sizes)``.

    ``labels[r, c]`` is the region index (0, 1, ... in row-major order of first cells), -1 on
    blocked cells; ``sizes[k]`` the number of cells of region k (both int64).
    :func:`scipy.ndimage.label` with its default 4-connected structure does the labelling
    (it numbers regions in that order too, from 1, with 0 for the background).
    """
    blocked = _map(blocked, "label_components")
    labels, n = ndimage.label(~blocked)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)[1:]
    return labels.astype(np.int64) - 1, sizes.astype(np.int64)
