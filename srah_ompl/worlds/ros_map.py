"""ROS map_server maps: the YAML file and the greyscale image it names, as an occupancy grid.

A YAML file names an image and gives ``resolution`` (metres per pixel), ``origin`` [x, y,
yaw] (the pose of the bottom-left pixel's outer corner), ``negate``, ``occupied_thresh``,
``free_thresh`` and optionally ``mode`` (trinary, scale or raw). A pixel of brightness
``shade`` in [0, 1] (the mean of its colour channels) has occupancy ``p = 1 - shade``
(``shade`` when negated). It is occupied when ``p > occupied_thresh``, free when ``p <
free_thresh`` and unknown otherwise, as in the ROS 1 map_server and nav2's ``map_io.cpp``.
The modes give the values of a ``nav_msgs/OccupancyGrid``: trinary 100 / 0 / -1; scale the
same but in-between pixels get ``rint(100 (p - free) / (occupied - free))`` and pixels that
are not fully opaque are unknown; raw the pixel value ``round(255 shade)`` itself when it
lies in [0, 100], else unknown. (In trinary mode an image's alpha channel is averaged in
with the colours, as nav2 does.) A cell is blocked when its value is at least
``lethal_threshold`` (100, like the lethal threshold of nav2's static costmap layer) or when
it is unknown, unless ``unknown_free``.

Images are PGM (P5 binary and P2 ASCII) or PNG, read with Pillow
(:mod:`srah_ompl.worlds.map_image`). The YAML is read with PyYAML's ``yaml.safe_load``; numbers written without a
decimal point but with an exponent (``5e-2``), which YAML 1.1 reads as strings but the
YAML 1.2 parsers of ROS read as numbers, are numbers here too. A key may appear only once.
The image's top row becomes the map's top row: the rows are flipped once, in
:func:`load_ros_map`. Every problem with a file raises
:class:`~srah_ompl.worlds.map_input.MapError` naming the file and, where there is one, the line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from srah_ompl.base.files import read_text
from srah_ompl.base.geometry import MapFrame
from srah_ompl.base.limits import MAX_NESTING, MAX_TEXT_BYTES, shown
from srah_ompl.worlds.map_image import read_image
from srah_ompl.worlds.map_input import MapError

__all__ = ["OccupancyMap", "load_ros_map", "parse_map_yaml", "MODES"]

#: Values of a ``nav_msgs/OccupancyGrid`` cell.
OCC_FREE, OCC_OCCUPIED, OCC_UNKNOWN = 0, 100, -1
MODES = ("trinary", "scale", "raw")

# --------------------------------------------------------------------------- ROS YAML

# A YAML 1.2 (core schema) decimal number; PyYAML resolves YAML 1.1, where "5e-2" is a string.
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _yaml_error(path: Path, exc: yaml.YAMLError) -> MapError:
    """One line naming the file and, where PyYAML gives one, the line of the problem."""
    mark = getattr(exc, "problem_mark", None)
    where = f"{path}:{mark.line + 1}" if mark is not None else f"{path}"
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    context = getattr(exc, "context", None)
    context_mark = getattr(exc, "context_mark", None)
    if context and context_mark is not None and (mark is None or context_mark.line != mark.line):
        context = f"{context} on line {context_mark.line + 1}"
    if context:
        # PyYAML phrases some problems as the second half of a sentence ("but found ...").
        problem = f"{context}, {problem}" if problem.startswith("but ") else f"{problem} ({context})"
    return MapError(f"{where}: not valid YAML: {problem}")


class _MapYamlLoader(yaml.SafeLoader):
    """PyYAML's safe loader without aliases (a map's YAML never needs them, and nested
    aliases expand exponentially) and with lists and mappings nested at most MAX_NESTING deep."""

    _depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None, None, "aliases (*name) are not allowed in a map's YAML file",
                event.start_mark)
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                raise yaml.composer.ComposerError(
                    None, None, f"lists or mappings nested more than {MAX_NESTING} deep",
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def parse_map_yaml(path: str | Path) -> dict[str, tuple[object, int]]:
    """Read a map's YAML file with ``yaml.safe_load``: ``{key: (value, line)}``.

    The file must hold one mapping of keys to values; ``line`` is the (1-based) line of the
    key, for messages. Values are whatever ``yaml.safe_load`` makes of them (str, int,
    float, bool, list, dict, ...); the loader checks their types.

    Raises
    ------
    MapError
        On a file that cannot be read, is not valid YAML, is empty, is not a mapping, or
        repeats a key; the message names the file and, where there is one, the line.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.yaml")
    >>> _ = open(f, "w").write("image: m.pgm  # the image\\nresolution: 0.05\\norigin: [0, 0, 0]\\n")
    >>> parse_map_yaml(f)
    {'image': ('m.pgm', 1), 'resolution': (0.05, 2), 'origin': ([0, 0, 0], 3)}
    """
    path = Path(path)
    try:
        text = read_text(path, MAX_TEXT_BYTES)
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{path}: cannot read: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        # The node tree gives the line of every key and shows repeated keys, which
        # safe_load silently collapses into the last one.
        loader = _MapYamlLoader(text)
        try:
            root = loader.get_single_node()
            data = None if root is None else loader.construct_document(root)
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        raise _yaml_error(path, exc) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise MapError(f"{path}: not valid YAML: {shown(str(exc), 100)}") from None
    if root is None:
        raise MapError(f"{path}: the file is empty (expected 'key: value' lines)")
    if not isinstance(root, yaml.MappingNode) or not isinstance(data, dict):
        kind = "list" if isinstance(root, yaml.SequenceNode) else "single value"
        raise MapError(
            f"{path}:{root.start_mark.line + 1}: expected 'key: value' lines, got a {kind}"
        )
    lines: dict[str, int] = {}
    for key_node, _ in root.value:
        if not isinstance(key_node, yaml.ScalarNode):
            raise MapError(f"{path}:{key_node.start_mark.line + 1}: a key must be a plain name")
        line = key_node.start_mark.line + 1
        if key_node.value in lines:
            raise MapError(
                f"{path}:{line}: key {key_node.value!r} appears twice "
                f"(first on line {lines[key_node.value]})"
            )
        lines[key_node.value] = line
    first = root.start_mark.line + 1
    # Keys brought in by a YAML merge ("<<") have no line of their own: the mapping's first.
    return {str(key): (value, lines.get(str(key), first)) for key, value in data.items()}


# --------------------------------------------------------------------------- ROS maps


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """A ROS map_server map: the grid, its occupancy values and its placement in metres.

    Attributes
    ----------
    blocked : (H, W) bool array
        The planning grid, row 0 at the bottom (the image's last row).
    occupancy : (H, W) int8 array
        ``nav_msgs/OccupancyGrid`` values: 0 free, 100 occupied, -1 unknown, in between for
        scale and raw modes; same orientation as ``blocked``.
    resolution : float
        Metres per cell.
    origin : (x, y, yaw)
        The world pose of the outer bottom-left corner of cell (0, 0).
    mode, negate, occupied_thresh, free_thresh
        As read from the YAML file.
    image : Path
        The image file.
    """

    blocked: np.ndarray
    occupancy: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    mode: str
    negate: bool
    occupied_thresh: float
    free_thresh: float
    image: Path

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    def cell_to_world(self, row, col):
        """The world (x, y) in metres of the centre of cell (row, col).

        The cell's centre in the map frame is ((col + 0.5) res, (row + 0.5) res); it is
        rotated by the origin's yaw and shifted by the origin. Works elementwise on arrays.

        Examples
        --------
        >>> m = OccupancyMap(np.zeros((2, 2), bool), np.zeros((2, 2), np.int8), 0.5,
        ...                  (1.0, 2.0, 0.0), "trinary", False, 0.65, 0.196, Path("x"))
        >>> m.cell_to_world(1, 0)
        (1.25, 2.75)
        >>> m.world_to_cell(1.25, 2.75)
        (1, 0)
        """
        u = (np.asarray(col, dtype=np.float64) + 0.5) * self.resolution
        v = (np.asarray(row, dtype=np.float64) + 0.5) * self.resolution
        ox, oy, yaw = self.origin
        cy, sy = math.cos(yaw), math.sin(yaw)
        x = ox + cy * u - sy * v
        y = oy + sy * u + cy * v
        if x.ndim == 0:
            return float(x), float(y)
        return x, y

    def world_to_cell(self, x, y):
        """The (row, col) of the cell holding world point (x, y) (metres); elementwise.

        The inverse of :meth:`cell_to_world` for every point of a cell (floor of the map-frame
        coordinates over the resolution). The result may lie outside the map; see
        :meth:`contains`.
        """
        ox, oy, yaw = self.origin
        dx = np.asarray(x, dtype=np.float64) - ox
        dy = np.asarray(y, dtype=np.float64) - oy
        cy, sy = math.cos(yaw), math.sin(yaw)
        u = cy * dx + sy * dy
        v = -sy * dx + cy * dy
        col = np.floor(u / self.resolution).astype(np.int64)
        row = np.floor(v / self.resolution).astype(np.int64)
        if row.ndim == 0:
            return int(row), int(col)
        return row, col

    @property
    def frame(self) -> MapFrame:
        """The map frame: ``resolution`` metres per cell, placed at ``origin``."""
        return MapFrame(self.resolution, self.origin)

    def contains(self, row, col) -> bool:
        """Whether (row, col) is a cell of the map."""
        h, w = self.blocked.shape
        return bool(0 <= row < h and 0 <= col < w)


def _as_number(value):
    """``value`` as an int or float, or None when it is not a number (bools are not)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value if abs(value) < 2**1000 else (math.inf if value > 0 else -math.inf)
    if isinstance(value, float):
        return value
    if isinstance(value, str) and _NUMBER.match(value.strip()):
        return float(value)
    return None


def _get(doc, path: Path, key: str, kinds, what: str, default=None, required=True):
    if key not in doc:
        if required:
            raise MapError(f"{path}: missing key {key!r} ({what})")
        return default, 0
    value, line = doc[key]
    if float in kinds:
        number = _as_number(value)
        if number is None:
            raise MapError(f"{path}:{line}: key {key!r} must be {what}, got {shown(value)}")
        if not math.isfinite(number):
            raise MapError(f"{path}:{line}: key {key!r} must be a finite number, got {shown(value)}")
        return number, line
    if isinstance(value, bool) and bool not in kinds:
        ok = False
    else:
        ok = isinstance(value, kinds)
    if not ok:
        raise MapError(f"{path}:{line}: key {key!r} must be {what}, got {shown(value)}")
    return value, line


def load_ros_map(
    path: str | Path, *, unknown_free: bool = False, lethal_threshold: int = OCC_OCCUPIED
) -> OccupancyMap:
    """Read a ROS map_server map: the YAML file and the image it names.

    Parameters
    ----------
    path : str or Path
        The ``.yaml`` file; a relative ``image`` is taken relative to its folder.
    unknown_free : bool
        Treat unknown cells as free (default: blocked).
    lethal_threshold : int
        Occupancy values at or above this are blocked (default 100).

    Returns
    -------
    OccupancyMap

    Raises
    ------
    MapError
        On a missing or ill-typed key (named), thresholds outside 0 <= free_thresh <
        occupied_thresh <= 1, a resolution that is not positive, an origin that is not
        three numbers, an unknown mode, or an unreadable or missing image.
    """
    path = Path(path)
    doc = parse_map_yaml(path)
    num = (int, float)
    image_name, image_line = _get(doc, path, "image", (str,), "the image file name")
    if not image_name:
        raise MapError(f"{path}:{image_line}: key 'image' is empty")
    resolution, line = _get(doc, path, "resolution", num, "a number (metres per pixel)")
    if not (resolution > 0 and math.isfinite(resolution)):
        raise MapError(f"{path}:{line}: key 'resolution' must be > 0, got {shown(resolution)}")
    origin, line = _get(doc, path, "origin", (list,), "a list [x, y, yaw]")
    if len(origin) != 3 or any(_as_number(v) is None for v in origin):
        raise MapError(f"{path}:{line}: key 'origin' must be three numbers [x, y, yaw], got {shown(origin)}")
    origin = [_as_number(v) for v in origin]
    if not all(math.isfinite(v) for v in origin):
        raise MapError(f"{path}:{line}: key 'origin' must be three finite numbers, got {shown(origin)}")
    negate, line = _get(doc, path, "negate", (int, bool), "0 or 1")
    if negate not in (0, 1):
        raise MapError(f"{path}:{line}: key 'negate' must be 0 or 1, got {shown(negate)}")
    occ_t, occ_line = _get(doc, path, "occupied_thresh", num, "a number in [0, 1]")
    free_t, free_line = _get(doc, path, "free_thresh", num, "a number in [0, 1]")
    if not 0.0 <= occ_t <= 1.0:
        raise MapError(f"{path}:{occ_line}: key 'occupied_thresh' must lie in [0, 1], got {shown(occ_t)}")
    if not 0.0 <= free_t <= 1.0:
        raise MapError(f"{path}:{free_line}: key 'free_thresh' must lie in [0, 1], got {shown(free_t)}")
    if not free_t < occ_t:
        raise MapError(
            f"{path}:{free_line}: key 'free_thresh' ({free_t}) must be below 'occupied_thresh' ({occ_t})"
        )
    mode, line = _get(doc, path, "mode", (str,), "trinary, scale or raw", "trinary", required=False)
    mode = mode.lower()
    if mode not in MODES:
        raise MapError(f"{path}:{line}: key 'mode' must be one of {', '.join(MODES)}, got {shown(mode)}")

    image = Path(image_name)
    if not image.is_absolute():
        image = path.parent / image
    if not image.is_file():
        raise MapError(f"{path}:{image_line}: key 'image': image file {str(image)!r} not found")
    img = read_image(image)
    occupancy = _occupancy(img, mode, bool(negate), float(occ_t), float(free_t))
    occupancy = np.ascontiguousarray(occupancy[::-1])  # image top row -> map top row
    unknown = occupancy == OCC_UNKNOWN
    blocked = occupancy >= lethal_threshold
    if not unknown_free:
        blocked |= unknown
    return OccupancyMap(
        np.ascontiguousarray(blocked), occupancy, float(resolution),
        (float(origin[0]), float(origin[1]), float(origin[2])), mode, bool(negate),
        float(occ_t), float(free_t), image,
    )


def _occupancy(img: np.ndarray, mode: str, negate: bool, occ_t: float, free_t: float) -> np.ndarray:
    channels = img.shape[2]
    has_alpha = channels in (2, 4)
    colour = img[:, :, : channels - 1] if has_alpha else img
    alpha = img[:, :, -1] if has_alpha else None
    if mode == "trinary" and has_alpha:
        shade = img.mean(axis=2)  # nav2 averages alpha in with the colours in trinary mode
    else:
        shade = colour.mean(axis=2)
    occ = shade if negate else 1.0 - shade
    out = np.full(shade.shape, OCC_UNKNOWN, dtype=np.int8)
    if mode == "raw":
        value = np.round(shade * 255.0)
        ok = (value >= 0) & (value <= 100)
        out[ok] = value[ok].astype(np.int8)
        return out
    occupied = occ > occ_t
    free = occ < free_t
    out[occupied] = OCC_OCCUPIED
    out[free] = OCC_FREE
    if mode == "scale":
        between = ~occupied & ~free
        out[between] = np.rint((occ[between] - free_t) / (occ_t - free_t) * 100.0).astype(np.int8)
        if alpha is not None:
            out[alpha < 1.0] = OCC_UNKNOWN
    return out
