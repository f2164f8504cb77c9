"""Argument checks shared by the public functions of :mod:`grid`.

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


def _map(blocked, fn: str = "", name: str = "blocked") -> np.ndarray:
    """``blocked`` as a C-contiguous 2-D bool array (lists and integer arrays accepted)."""
    if not (isinstance(blocked, np.ndarray) and blocked.dtype == np.bool_):
        blocked = _array(blocked, fn, name)
        if blocked.dtype.kind not in _MAP_KINDS:
            raise TypeError(
                f"{_pre(fn)}{name} must be a bool, integer or float array, got dtype {blocked.dtype}"
            )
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


def _number(value, fn: str, name: str) -> float:
    """A finite real number >= 0, as float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{_pre(fn)}{name} must be finite and >= 0, got {value!r}")
    v = float(value)
    if not (0.0 <= v < math.inf):
        raise ValueError(f"{_pre(fn)}{name} must be finite and >= 0, got {value!r}")
    return v


def _cell(blocked: np.ndarray, cell: Cell, name: str, fn: str = "") -> tuple[int, int]:
    """A free (row, col) cell of the map."""
    try:
        r, c = cell
        r = _int(r, fn, name)
        c = _int(c, fn, name)
    except (TypeError, ValueError):
        raise ValueError(f"{_pre(fn)}{name} must be a (row, col) pair of ints, got {cell!r}") from None
    h, w = blocked.shape
    if not (0 <= r < h and 0 <= c < w):
        raise ValueError(f"{_pre(fn)}{name} {(r, c)} is outside the {h} x {w} map")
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


def _phi(phi, blocked: np.ndarray, fn: str = "", name: str = "phi") -> np.ndarray:
    """A read-only risk array: float64, the map's shape, finite and >= 0, C-contiguous
    (:data:`_NO_PHI` for None)."""
    if phi is None:
        return _NO_PHI
    phi = _real_array(phi, fn, name)
    if phi.shape != blocked.shape:
        raise ValueError(f"{_pre(fn)}{name} has shape {phi.shape}, the map {blocked.shape}")
    _finite_nonnegative(phi, fn, name)
    if not phi.flags.c_contiguous:
        phi = np.ascontiguousarray(phi)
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
