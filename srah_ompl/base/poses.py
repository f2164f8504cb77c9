"""Poses along a path: points (x, y) with a heading yaw, optionally resampled by spacing."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["poses_along"]


def poses_along(path, spacing: float | None = None, start_yaw: float | None = None,
                goal_yaw: float | None = None) -> np.ndarray:
    """The poses (x, y, yaw) of a polyline, in its units, yaw in radians.

    ``spacing`` None keeps the vertices; otherwise consecutive poses are at most
    ``spacing`` apart along the path and every vertex is kept (each segment is cut into
    equal pieces). A pose's yaw is the direction of the segment ahead of it; the last pose
    takes ``goal_yaw`` if given, else the last segment's direction, and the first takes
    ``start_yaw`` if given. Zero-length segments keep the previous direction.

    Examples
    --------
    >>> p = poses_along([(0, 0), (2, 0), (2, 1)], spacing=1.0, goal_yaw=0.0)
    >>> p[:, :2].tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]
    >>> np.round(p[:, 2], 4).tolist()
    [0.0, 0.0, 1.5708, 0.0]
    """
    pts = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if spacing is not None and not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a finite number > 0 or None, got {spacing!r}")
    if len(pts) == 0:
        return np.zeros((0, 3))
    d = np.diff(pts, axis=0)
    seg_yaw = np.arctan2(d[:, 1], d[:, 0])
    seg_len = np.hypot(d[:, 0], d[:, 1])
    for i in range(len(seg_yaw)):  # a zero-length segment keeps the direction before it
        if seg_len[i] == 0.0 and i:
            seg_yaw[i] = seg_yaw[i - 1]
    out = []
    for i in range(len(d)):
        k = 1 if spacing is None else max(1, math.ceil(seg_len[i] / spacing - 1e-9))
        t = np.arange(k)[:, None] / k
        piece = pts[i] + t * d[i]
        out.append(np.column_stack([piece, np.full(k, seg_yaw[i])]))
    last_yaw = seg_yaw[-1] if len(seg_yaw) else 0.0
    out.append(np.array([[pts[-1, 0], pts[-1, 1], last_yaw]]))
    poses = np.vstack(out)
    if start_yaw is not None:
        poses[0, 2] = start_yaw
    if goal_yaw is not None:
        poses[-1, 2] = goal_yaw
    return poses
