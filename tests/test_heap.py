"""The compiled searches' one heap (grid._heap) against a sorted list."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from grid import _heap as heap

# (op, k1, k2): op 0 push, 1 pop, 2 change the key of a queued item, 3 remove a queued item
OPS = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 4), st.integers(0, 3)), max_size=80)


def _valid(k1, k2, item, pos, n):
    for i in range(1, n):
        up = (i - 1) // 2
        assert (k1[up], k2[up], item[up]) < (k1[i], k2[i], item[i])
    if pos.size:
        assert all(pos[item[i]] == i for i in range(n))


@given(OPS, st.booleans(), st.booleans())
def test_pops_come_in_key_order_whatever_the_operations(ops, indexed, floats):
    cap = 100
    k1 = np.zeros(cap) if floats else np.zeros(cap, np.int64)
    k2 = np.zeros(cap) if floats else np.zeros(cap, np.int64)
    item = np.zeros(cap, np.int64)
    pos = np.full(cap, -1, np.int64) if indexed else np.zeros(0, np.int64)
    queued: dict[int, tuple] = {}  # item -> (k1, k2): the oracle
    n = 0
    for step, (op, a, b) in enumerate(ops):
        if op == 0 or not queued:
            heap.push(k1, k2, item, pos, n, a, b, step)
            queued[step] = (a, b)
            n += 1
        elif op == 1:
            least = min(queued, key=lambda x: (*queued[x], x))
            assert item[0] == least
            del queued[least]
            n -= 1
            heap.pop(k1, k2, item, pos, n)
        elif indexed:
            x = sorted(queued)[a % len(queued)]
            i = pos[x]
            if op == 2:
                old = (k1[i], k2[i], x)
                k1[i], k2[i] = b, a
                queued[x] = (b, a)
                if (b, a, x) < old:
                    heap.sift_up(k1, k2, item, pos, i)
                else:
                    heap.sift_down(k1, k2, item, pos, i, n)
            else:
                del queued[x]
                n -= 1
                heap.remove(k1, k2, item, pos, i, n)
                assert pos[x] == -1
        _valid(k1, k2, item, pos, n)
        assert n == len(queued)


@given(st.lists(st.integers(0, 5), max_size=60))
def test_the_one_key_heap_pops_its_keys_in_order(keys):
    qd = np.zeros(len(keys) + 1, np.int64)
    qv = np.zeros(len(keys) + 1, np.int64)
    for n, k in enumerate(keys):
        heap.push_one(qd, qv, n, k, n)
    popped = []
    for n in range(len(keys) - 1, -1, -1):
        popped.append((int(qd[0]), int(qv[0])))
        heap.pop_one(qd, qv, n)
    assert [k for k, _ in popped] == sorted(keys)
    assert sorted(popped) == sorted(zip(keys, range(len(keys))))
