"""Draw ``room.pgm``, the small ROS map_server map shipped with the examples (``room.yaml``).

A 5 m x 3 m room at 5 cm per pixel (100 x 60 pixels), its origin at (-2.5, -1.5) m: walls
round the edge, a wall across the middle with a doorway near the top, and a box left of it.
The start (-1.8, -0.5) and the goal (1.5, 0.4) of the README's examples lie on either side.

    python examples/maps/make_room.py    # rewrites room.pgm beside this file
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

FREE, WALL = 254, 0


def room() -> np.ndarray:
    """The image as an (60, 100) uint8 array, top row first (0: wall, 254: free)."""
    img = np.full((60, 100), FREE, dtype=np.uint8)
    img[:2, :] = img[-2:, :] = img[:, :2] = img[:, -2:] = WALL  # 10 cm walls round the room
    img[14:, 49:52] = WALL       # the middle wall, x in [-0.05, 0.1] m, up to y = 0.8 m
    img[30:42, 20:28] = WALL     # a box, x in [-1.5, -1.1] m, y in [-0.6, 0.0] m
    return img


def write_pgm(path: Path, img: np.ndarray) -> None:
    """Write ``img`` as a binary (P5) PGM with maxval 255."""
    h, w = img.shape
    path.write_bytes(f"P5\n{w} {h}\n255\n".encode() + img.tobytes())


if __name__ == "__main__":
    write_pgm(Path(__file__).with_name("room.pgm"), room())
