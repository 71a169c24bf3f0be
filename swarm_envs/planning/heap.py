"""A numba binary min-heap with lazy deletion, for the heap variants of the searches.

The heap is four parallel arrays (structure of arrays) so that a sift touches contiguous
memory: ``key`` (the priority), ``tie`` (the first tie-breaker), ``seq`` (a unique insertion
counter, the last tie-breaker) and ``node`` (a flat cell index, ``row * W + col``). Entries
are ordered lexicographically by ``(key, tie, seq)``; because ``seq`` is unique the order is
total and every pop is deterministic.

Lazy deletion: a decrease of a node's priority pushes a new entry and leaves the old one in
place; the search skips entries whose node is already closed when they surface. Capacity
grows by doubling, so no bound on the number of pushes has to be allocated up front.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def heap_new(capacity):
    capacity = max(capacity, 16)
    return (
        np.empty(capacity, dtype=np.float64),
        np.empty(capacity, dtype=np.float64),
        np.empty(capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.int32),
    )


@numba.njit(cache=True)
def heap_grow(key, tie, seq, node):
    n = key.shape[0]
    k2 = np.empty(2 * n, dtype=np.float64)
    t2 = np.empty(2 * n, dtype=np.float64)
    s2 = np.empty(2 * n, dtype=np.int64)
    n2 = np.empty(2 * n, dtype=np.int32)
    k2[:n] = key
    t2[:n] = tie
    s2[:n] = seq
    n2[:n] = node
    return k2, t2, s2, n2


@numba.njit(cache=True)
def _less(k1, t1, s1, k2, t2, s2):
    if k1 != k2:
        return k1 < k2
    if t1 != t2:
        return t1 < t2
    return s1 < s2


@numba.njit(cache=True)
def heap_push(key, tie, seq, node, size, k, t, s, v):
    """Insert ``(k, t, s, v)`` into a heap of ``size`` entries (capacity must allow one more)."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if _less(k, t, s, key[parent], tie[parent], seq[parent]):
            key[i] = key[parent]
            tie[i] = tie[parent]
            seq[i] = seq[parent]
            node[i] = node[parent]
            i = parent
        else:
            break
    key[i] = k
    tie[i] = t
    seq[i] = s
    node[i] = v
    return size + 1


@numba.njit(cache=True)
def heap_pop(key, tie, seq, node, size):
    """Remove the root; returns ``(node, new_size)``. The caller reads ``key[0]`` first if it needs it."""
    top = node[0]
    size -= 1
    if size > 0:
        k = key[size]
        t = tie[size]
        s = seq[size]
        v = node[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            right = child + 1
            if right < size and _less(key[right], tie[right], seq[right], key[child], tie[child], seq[child]):
                child = right
            if _less(key[child], tie[child], seq[child], k, t, s):
                key[i] = key[child]
                tie[i] = tie[child]
                seq[i] = seq[child]
                node[i] = node[child]
                i = child
            else:
                break
        key[i] = k
        tie[i] = t
        seq[i] = s
        node[i] = v
    return top, size
