"""A quick picture of one plan: obstacles, phi shading and the path (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import grid  # noqa: E402
from srah_ompl.base.files import replacing  # noqa: E402

__all__ = ["plot_plan"]


def plot_plan(world, result, out: str, title: str = "") -> None:
    """Save a PNG of ``world`` with phi > 0 shaded orange and ``result.path`` drawn."""
    h, w = world.blocked.shape
    phi = grid.phi(world.blocked)
    img = np.ones((h, w, 3))
    shade = np.clip(phi / 2.0, 0, 1)[..., None]
    img = img * (1 - shade) + shade * np.array([1.0, 0.6, 0.2])
    img[world.blocked] = 0.15
    fig, ax = plt.subplots(figsize=(5, 5 * h / w + 0.3))
    ax.imshow(img, origin="lower", extent=(0, w, 0, h), interpolation="nearest")
    if result.path is not None:
        pts = world.frame.points_to_raster(result.path)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="#0072B2", lw=2, label="path")
    for point, mark in ((world.start_raster, "o"), (world.goal_raster, "*")):
        ax.plot(*point, mark, color="#009E73", ms=10)
    ax.set_xlabel("column (cells)")
    ax.set_ylabel("row (cells)")
    ax.set_title(title)
    with replacing(out) as f:
        fig.savefig(f, dpi=150, bbox_inches="tight", format=Path(out).suffix.lstrip(".").lower())
    plt.close(fig)
