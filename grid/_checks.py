"""Argument checks shared by the public functions of :mod:`grid` and of
:mod:`srah_ompl` (the exact raster geometry, clearance, D* Lite): the one set of them.

The compiled kernels index their arrays without bounds checks, so every public function
validates shapes, dtypes, values and indices here first and raises ValueError or TypeError
naming the function and the argument. Each check is O(1) or one vectorised pass.
"""

from __future__ import annotations

import math
import operator

import numba
import numpy as np

Cell = tuple[int, int]

# Array dtype kinds a map may have (truthiness gives blocked), and numeric kinds.
_MAP_KINDS = "biuf"
_REAL_KINDS = "biuf"

#: "No phi": the kernels take an empty array instead of None.
_NO_PHI = np.zeros((0, 0), dtype=np.float64)


def _array(value, fn: str, name: str) -> np.ndarray:
    if isinstance(value, np.ndarray):
        return value
    try:
        return np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{fn}: {name} must be an array, got {type(value).__name__} ({exc})") from None


def _map(blocked, fn: str = "", name: str = "blocked", kinds: str = _MAP_KINDS) -> np.ndarray:
    """``blocked`` as a C-contiguous 2-D bool array (lists and integer arrays accepted; float
    arrays, truthy where blocked, unless ``kinds`` is "biu")."""
    if not (isinstance(blocked, np.ndarray) and blocked.dtype == np.bool_):
        blocked = _array(blocked, fn, name)
        if blocked.dtype.kind not in kinds:
            what = ("a bool, integer or float array" if "f" in kinds
                    else "a boolean (or integer 0/1) array")
            raise TypeError(f"{_pre(fn)}{name} must be {what}, got dtype {blocked.dtype}")
        if blocked.dtype.kind == "f" and not np.isfinite(blocked).all():
            raise ValueError(f"{_pre(fn)}{name} must be finite (truthy where blocked)")
        blocked = blocked.astype(np.bool_)
    if blocked.ndim != 2:
        raise ValueError(f"{_pre(fn)}{name} must be a 2-D array, got shape {blocked.shape}")
    # One memory layout keeps the kernels to one compiled version each.
    if not blocked.flags.c_contiguous:
        blocked = np.ascontiguousarray(blocked)
    return blocked


def _pre(fn: str) -> str:
    return f"{fn}: " if fn else ""


def _int(value, fn: str, name: str) -> int:
    """An integer (Python or numpy int, or an integral float), as int."""
    try:
        return operator.index(value)
    except TypeError:
        pass
    if isinstance(value, (float, np.floating)) and math.isfinite(value) and value == int(value):
        return int(value)
    raise TypeError(f"{_pre(fn)}{name} must be an integer, got {value!r}")


def _count(value, fn: str, name: str, least: int) -> int:
    """An integer >= ``least`` (:func:`_int`), as int."""
    value = _int(value, fn, name)
    if value < least:
        raise ValueError(f"{_pre(fn)}{name} must be >= {least}, got {value!r}")
    return value


def _number(value, fn: str, name: str) -> float:
    """A finite real number >= 0, as float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{_pre(fn)}{name} must be finite and >= 0, got {value!r}")
    v = float(value)
    if not (0.0 <= v < math.inf):
        raise ValueError(f"{_pre(fn)}{name} must be finite and >= 0, got {value!r}")
    return v


def _on_map(cell: Cell, shape: tuple[int, int], name: str, fn: str = "") -> tuple[int, int]:
    """A (row, col) cell inside a map of ``shape`` (ints, or integral floats)."""
    try:
        r, c = cell
        r = _int(r, fn, name)
        c = _int(c, fn, name)
    except (TypeError, ValueError):
        raise ValueError(f"{_pre(fn)}{name} must be a (row, col) pair of ints, got {cell!r}") from None
    h, w = shape
    if not (0 <= r < h and 0 <= c < w):
        raise ValueError(f"{_pre(fn)}{name} {(r, c)} is outside the {h} x {w} map")
    return r, c


def _cell(blocked: np.ndarray, cell: Cell, name: str, fn: str = "") -> tuple[int, int]:
    """A free (row, col) cell of the map."""
    r, c = _on_map(cell, blocked.shape, name, fn)
    if blocked[r, c]:
        raise ValueError(f"{_pre(fn)}{name} {(r, c)} is blocked")
    return r, c


def _diagonal(connectivity: int, fn: str = "") -> bool:
    try:
        k = None if isinstance(connectivity, bool) else _int(connectivity, fn, "connectivity")
    except TypeError:
        k = None
    if k == 4:
        return False
    if k == 8:
        return True
    raise ValueError(f"{_pre(fn)}connectivity must be 4 or 8, got {connectivity!r}")


def _finite_nonnegative(arr: np.ndarray, fn: str, name: str) -> None:
    """Raise unless every entry of the float array is finite and >= 0 (one pass)."""
    if arr.size and not (np.isfinite(arr).all() and arr.min() >= 0.0):
        bad = np.argwhere(~(np.isfinite(arr) & (arr >= 0.0)))[0]
        where = tuple(int(i) for i in bad)
        raise ValueError(
            f"{_pre(fn)}{name} must be >= 0 and finite, got {arr[where]!r} at {where}"
        )


def _real_array(value, fn: str, name: str) -> np.ndarray:
    """``value`` as a float64 array; TypeError for non-real dtypes."""
    arr = _array(value, fn, name)
    if arr.dtype != np.float64:
        if arr.dtype.kind not in _REAL_KINDS:
            raise TypeError(f"{_pre(fn)}{name} must be a real-valued array, got dtype {arr.dtype}")
        arr = arr.astype(np.float64)
    return arr


def _field(values, shape: tuple[int, int], fn: str = "", name: str = "phi") -> np.ndarray:
    """A real array of the map's ``shape`` as C-contiguous float64 (values not checked)."""
    arr = _real_array(values, fn, name)
    if arr.shape != shape:
        raise ValueError(f"{_pre(fn)}{name} has shape {arr.shape}, the map {shape}")
    if not arr.flags.c_contiguous:
        arr = np.ascontiguousarray(arr)
    return arr


def _phi(phi, blocked: np.ndarray, fn: str = "", name: str = "phi") -> np.ndarray:
    """A read-only risk array: float64, the map's shape, finite and >= 0, C-contiguous
    (:data:`_NO_PHI` for None)."""
    if phi is None:
        return _NO_PHI
    phi = _field(phi, blocked.shape, fn, name)
    _finite_nonnegative(phi, fn, name)
    return phi


def _phi_out(phi_arr, blocked: np.ndarray, fn: str, name: str = "phi_arr") -> np.ndarray:
    """An array updated in place: a writeable float64 ndarray of the map's shape (O(1))."""
    if not isinstance(phi_arr, np.ndarray):
        raise TypeError(f"{fn}: {name} must be a numpy array, got {type(phi_arr).__name__}")
    if phi_arr.dtype != np.float64:
        raise TypeError(f"{fn}: {name} must have dtype float64, got {phi_arr.dtype}")
    if phi_arr.shape != blocked.shape:
        raise ValueError(f"{fn}: blocked has shape {blocked.shape} but {name} has {phi_arr.shape}")
    if not phi_arr.flags.writeable:
        raise ValueError(f"{fn}: {name} is read-only, but is updated in place")
    return phi_arr


@numba.njit(cache=True)
def _first_outside(rc, h, w):
    """The index of the first of the (n, 2) cells outside the h x w map, or -1."""
    for k in range(rc.shape[0]):
        if not (0 <= rc[k, 0] < h and 0 <= rc[k, 1] < w):
            return k
    return -1


def _cells(cells, shape: tuple[int, int], fn: str, name: str = "cells"):
    """Changed cells as a C-contiguous (n, 2) int64 array, every cell inside the map; None if
    there are none."""
    try:
        rc = np.asarray(cells if isinstance(cells, (list, np.ndarray)) else list(cells))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{fn}: {name} must be (row, col) pairs of ints ({exc})") from None
    if rc.size == 0:
        return None
    if rc.dtype.kind not in "iu":
        if not (rc.dtype.kind == "f" and np.isfinite(rc).all() and (rc == np.round(rc)).all()):
            raise TypeError(f"{fn}: {name} must be (row, col) pairs of ints, got dtype {rc.dtype}")
    if rc.ndim != 2 or rc.shape[1] != 2:
        raise ValueError(f"{fn}: {name} must be (row, col) pairs, got an array of shape {rc.shape}")
    if not (rc.dtype == np.int64 and rc.flags.c_contiguous):
        rc = np.ascontiguousarray(rc, dtype=np.int64)
    k = _first_outside(rc, shape[0], shape[1])
    if k >= 0:
        h, w = shape
        raise ValueError(
            f"{fn}: {name} ({int(rc[k, 0])}, {int(rc[k, 1])}) is outside the {h} x {w} map"
        )
    return rc


def _size(width, height, fn: str) -> tuple[int, int]:
    """The map size as ints >= 1 (integral floats accepted)."""
    out = []
    for name, v in (("width", width), ("height", height)):
        try:
            n = operator.index(v)
        except TypeError:
            if not (isinstance(v, (float, np.floating)) and math.isfinite(v) and v == int(v)):
                raise TypeError(f"{fn}: {name} must be an integer, got {v!r}") from None
            n = int(v)
        if n < 1:
            raise ValueError(f"{fn}: {name} must be >= 1, got {v!r}")
        out.append(n)
    return out[0], out[1]


def _shape(shape, fn: str) -> tuple[int, int]:
    """A map shape (height, width) as ints >= 1."""
    try:
        height, width = shape
    except (TypeError, ValueError):
        raise TypeError(f"{fn}: shape must be a (height, width) pair, got {shape!r}") from None
    width, height = _size(width, height, fn)
    return height, width


def _point(p, fn: str, name: str) -> tuple[float, float]:
    """A finite point (x, y) as floats; TypeError or ValueError naming ``fn`` and ``name``."""
    try:
        x, y = p
        if not (type(x) is float and type(y) is float):  # floats, the common case, as they are
            if isinstance(x, (str, bytes, complex, np.complexfloating)) or isinstance(
                y, (str, bytes, complex, np.complexfloating)
            ):
                raise TypeError
            x = float(x)
            y = float(y)
    except (TypeError, ValueError):
        raise TypeError(f"{fn}: {name} must be an (x, y) pair of real numbers, got {p!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{fn}: {name} must be a finite point, got {p!r}")
    return x, y


def _of_kinds(value, fn: str, name: str, kinds: str, noun: str) -> np.ndarray:
    """``value`` as an array of one of the dtype kinds "biu" (a map) or "biuf" (costs);
    ``noun`` says what it must be when it is no array at all."""
    arr = value
    if not isinstance(arr, np.ndarray):
        try:
            arr = np.asarray(arr)
        except (TypeError, ValueError):
            raise TypeError(f"{fn}: {name} must be {noun}, got {type(value).__name__}") from None
    if arr.dtype.kind not in kinds:
        what = "a bool or integer" if kinds == "biu" else "a real-valued"
        raise TypeError(f"{fn}: {name} must be {what} array, got dtype {arr.dtype}")
    return arr


def _grid(arr, fn: str, name: str, kinds: str = "biuf") -> np.ndarray:
    """A non-empty 2-D array of one of the dtype kinds (O(1) for an ndarray)."""
    arr = _of_kinds(arr, fn, name, kinds, "a 2-D array")
    if arr.ndim != 2 or arr.size == 0:
        raise ValueError(f"{fn}: {name} must be a non-empty 2-D array, got shape {arr.shape}")
    return arr


def _points(points, fn: str, name: str = "points") -> np.ndarray:
    """A (k, 2) float64 array of finite points (k may be 0; (2,) is one point)."""
    arr = _of_kinds(points, fn, name, "biuf", "a (k, 2) array of points")
    if arr.size == 0:
        return np.zeros((0, 2))
    if arr.ndim == 1 and arr.shape[0] == 2:
        arr = arr.reshape(1, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{fn}: {name} must have shape (k, 2), got {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not np.isfinite(arr).all():
        raise ValueError(f"{fn}: {name} must be finite, got {arr[~np.isfinite(arr).all(axis=1)][0]}")
    return arr


def _raster(raster, width: int, height: int, fn: str, name: str, dtype) -> np.ndarray:
    """A map or cost field of height x width cells (flat or 2-D) as a flat C-contiguous array
    of ``dtype`` (uint8 for maps, float64 for costs)."""
    arr = _of_kinds(raster, fn, name, "biu" if dtype == np.uint8 else "biuf", "an array")
    if not (arr.ndim == 1 and arr.size == width * height or arr.shape == (height, width)):
        raise ValueError(
            f"{fn}: {name} has shape {arr.shape} but width x height is {width} x {height} "
            f"({width * height} cells)"
        )
    return np.ascontiguousarray(arr, dtype=dtype).ravel()
