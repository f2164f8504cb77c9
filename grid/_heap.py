"""The binary heap of the compiled searches: entries in parallel arrays, optionally indexed.

An entry is ``(k1[i], k2[i], item[i])`` at slot ``i`` of a heap of ``n`` entries; slot 0
holds the least. Entries are ordered lexicographically by ``(k1, k2, item)``: a total order
whenever the items are distinct, so the order of pops is fixed by the keys alone, whatever
the order of pushes and whichever correct heap holds them. Callers make the items distinct:
A* (:mod:`grid._kernels`) and Theta* (:mod:`grid._theta_kernel`) push a counter (ties on
``(f, h)`` go to the entry pushed first), D* Lite's queue (:mod:`grid._dstar_kernels`) holds
each vertex once.

``pos`` indexes the heap by item (``pos[item[i]] == i``), for a queue that changes or
removes the entry of a given item; a heap without it passes an empty array. Keys may be
floats or integers; the arrays are the caller's (the functions allocate nothing).

A heap ordered by one key alone, with ties in the order its shape leaves them, is
:func:`push_one` / :func:`pop_one`: D* Lite's probe (a budgeted Dijkstra, whose settled set
at the budget depends on the order of equal distances) keeps the order it always had, so
its plans and expansion counts are unchanged.

The functions run without numba's reference counting (as D* Lite's kernels do: it made a
heap operation about 8 times slower there).

Examples
--------
>>> import numpy as np
>>> k1, k2 = np.zeros(4), np.zeros(4)
>>> item, no_pos = np.zeros(4, np.int64), np.zeros(0, np.int64)
>>> n = 0
>>> for f, h, x in [(3.0, 1.0, 0), (2.0, 5.0, 1), (2.0, 5.0, 2), (2.0, 4.0, 3)]:
...     push(k1, k2, item, no_pos, n, f, h, x)
...     n += 1
>>> order = []
>>> while n > 0:
...     order.append(int(item[0]))
...     n -= 1
...     pop(k1, k2, item, no_pos, n)
>>> order
[3, 1, 2, 0]
"""

from __future__ import annotations

import numba

__all__ = ["before", "sift_up", "sift_down", "push", "pop", "remove", "push_one", "pop_one"]


def _jit(**options):
    return numba.njit(cache=True, _nrt=False, **options)


@_jit(inline="always")
def before(a1, a2, ai, b1, b2, bi):
    """Whether entry (a1, a2, ai) comes before entry (b1, b2, bi)."""
    if a1 != b1:
        return a1 < b1
    if a2 != b2:
        return a2 < b2
    return ai < bi


@_jit(inline="always")
def _move(k1, k2, item, pos, dst, src):
    k1[dst] = k1[src]
    k2[dst] = k2[src]
    item[dst] = item[src]
    if pos.shape[0] > 0:
        pos[item[dst]] = dst


@_jit(inline="always")
def _place(k1, k2, item, pos, i, x1, x2, xi):
    k1[i] = x1
    k2[i] = x2
    item[i] = xi
    if pos.shape[0] > 0:
        pos[xi] = i


@_jit(inline="always")
def _smaller_child(k1, k2, item, i, n):
    """The slot of the smaller child of slot i in a heap of n entries; -1 for a leaf."""
    c = 2 * i + 1
    if c >= n:
        return -1
    d = c + 1
    if d < n and before(k1[d], k2[d], item[d], k1[c], k2[c], item[c]):
        return d
    return c


@_jit()
def _rise(k1, k2, item, pos, i, x1, x2, xi):
    """Put entry (x1, x2, xi) into the hole at slot i, moving it up past its larger parents."""
    while i > 0:
        up = (i - 1) >> 1
        if not before(x1, x2, xi, k1[up], k2[up], item[up]):
            break
        _move(k1, k2, item, pos, i, up)
        i = up
    _place(k1, k2, item, pos, i, x1, x2, xi)


@_jit()
def sift_up(k1, k2, item, pos, i):
    """Move the entry at slot i up to its place (after its key fell)."""
    _rise(k1, k2, item, pos, i, k1[i], k2[i], item[i])


@_jit()
def sift_down(k1, k2, item, pos, i, n):
    """Move the entry at slot i of a heap of n entries down to its place (after its key rose)."""
    x1 = k1[i]
    x2 = k2[i]
    xi = item[i]
    while True:
        c = _smaller_child(k1, k2, item, i, n)
        if c < 0 or not before(k1[c], k2[c], item[c], x1, x2, xi):
            break
        _move(k1, k2, item, pos, i, c)
        i = c
    _place(k1, k2, item, pos, i, x1, x2, xi)


@_jit()
def push(k1, k2, item, pos, n, x1, x2, xi):
    """Add entry (x1, x2, xi) to a heap of n entries (the caller counts it: n + 1 after)."""
    _rise(k1, k2, item, pos, n, x1, x2, xi)


@_jit()
def pop(k1, k2, item, pos, n):
    """Remove the least entry; ``n`` is the number of entries left (the caller's count less one).

    The hole at the root moves down to a leaf along the smaller children, then the last
    entry rises from there: it usually belongs near the bottom, so this compares less than
    the textbook sift-down (the order of pops is the same: the order is total).
    """
    if pos.shape[0] > 0:
        pos[item[0]] = -1
    if n == 0:
        return
    i = 0
    while True:
        c = _smaller_child(k1, k2, item, i, n)
        if c < 0:
            break
        _move(k1, k2, item, pos, i, c)
        i = c
    _rise(k1, k2, item, pos, i, k1[n], k2[n], item[n])


@_jit()
def remove(k1, k2, item, pos, i, n):
    """Remove the entry at slot i; ``n`` is the number of entries left."""
    if pos.shape[0] > 0:
        pos[item[i]] = -1
    if i == n:
        return
    _place(k1, k2, item, pos, i, k1[n], k2[n], item[n])
    up = (i - 1) >> 1
    if i > 0 and before(k1[i], k2[i], item[i], k1[up], k2[up], item[up]):
        sift_up(k1, k2, item, pos, i)
    else:
        sift_down(k1, k2, item, pos, i, n)


@_jit()
def push_one(key, item, n, x, xi):
    """Add (x, xi) to a heap of n entries ordered by ``key`` alone; an equal key stays below."""
    i = n
    while i > 0:
        up = (i - 1) >> 1
        if key[up] <= x:
            break
        key[i] = key[up]
        item[i] = item[up]
        i = up
    key[i] = x
    item[i] = xi


@_jit()
def pop_one(key, item, n):
    """Remove the least entry of a heap ordered by ``key`` alone (textbook sift-down of the
    last entry from the root); ``n`` is the number of entries left."""
    x = key[n]
    xi = item[n]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and key[c + 1] < key[c]:
            c += 1
        if key[c] >= x:
            break
        key[i] = key[c]
        item[i] = item[c]
        i = c
    key[i] = x
    item[i] = xi
