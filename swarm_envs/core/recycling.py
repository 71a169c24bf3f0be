"""Observation buffers and info dicts that are written again only once nothing else holds them.

A step hands every agent its own (4, S, S) array. Making those as views of one (N, 4, S, S)
buffer is cheap for NumPy, but each view is still a new Python object: about 150-200 ns,
which for 1,024 agents is 150-200 us a step, more than moving the robots costs. So the
environment keeps a few buffers together with their per-agent views and hands the same view
objects out again, rewritten, when it can prove nobody else can see them.

The proof is CPython's reference count, the same evidence NumPy's own temporary elision
uses: a buffer is free when every one of its views, and the buffer itself, are referenced by
this pool and nothing else. Anything a user can keep shows up in those counts: the
observation dict (it references the views), a single view, a slice of a view (NumPy points a
view of a view at the buffer, so it counts on the buffer), ``np.asarray``, a ``memoryview``,
a ``torch.from_numpy`` tensor. A buffer some of whose arrays are still held is never
touched; a new one is made instead, so a caller that stores every observation gets fresh
arrays every step, exactly as without the pool. The usual loop holds the previous step's
observations while it computes the next step, so two buffers take turns.

Info dicts can be recycled the same way (``RecycledDicts``): long-lived dicts give the garbage
collector nothing new to scan, which pays from about a thousand agents on; below that, new
dicts are faster (the environment switches, see ``env.INFO_RECYCLING_MIN_AGENTS``).

Where reference counts do not give that proof (another Python implementation, or a
free-threaded build running without the GIL) the pool is switched off and every call makes
fresh arrays.
"""

from __future__ import annotations

import sys

import numpy as np

_getrefcount = getattr(sys, "getrefcount", None)
RECYCLING = (
    sys.implementation.name == "cpython"
    and _getrefcount is not None
    and getattr(sys, "_is_gil_enabled", lambda: True)()
)


class _Slot:
    __slots__ = ("buffer", "views", "by_name", "free_counts")

    def __init__(self, buffer, views: list, names: list | None) -> None:
        self.buffer = buffer  # what the views share (None for dicts)
        self.views = views
        # {name: view} over all views, never handed out itself: a caller gets a copy, which
        # costs one memcpy of the hash table instead of an insertion per entry
        self.by_name = None if names is None else dict(zip(names, views, strict=True))
        self.free_counts = None  # the counts of this slot while nothing outside holds it

    def counts(self) -> tuple[int, int]:
        shared = 0 if self.buffer is None else _getrefcount(self.buffer)
        return shared, max(map(_getrefcount, self.views), default=0)


class _Pool:
    """Up to ``slots`` slots, most recently used last; ``_new`` makes one."""

    def __init__(self, slots: int) -> None:
        self.slots = slots
        self._slots: list[_Slot] = []
        self.recycled = 0  # counters, for tests and profiling
        self.made = 0

    def _new(self) -> _Slot:
        raise NotImplementedError

    def _reusable(self, slot: _Slot) -> bool:
        return True

    def _take(self) -> _Slot:
        if RECYCLING:
            for k, slot in enumerate(self._slots):
                if slot.counts() == slot.free_counts and self._reusable(slot):
                    if k != len(self._slots) - 1:
                        self._slots.append(self._slots.pop(k))
                    self.recycled += 1
                    return slot
        slot = self._new()
        self.made += 1
        if not RECYCLING:
            return slot
        self._slots.append(slot)
        if len(self._slots) > self.slots:
            self._slots.pop(0)  # still held by someone: theirs to keep, no longer ours to reuse
        slot.free_counts = slot.counts()
        return slot

    def __getstate__(self) -> dict:
        """A copy (``copy.deepcopy``, pickle) starts with no slots: copied views would be arrays of
        their own, no longer views of the copied buffer."""
        state = self.__dict__.copy()
        state["_slots"] = []
        return state

    def forget(self) -> None:
        """Reuse nothing made so far (for dicts whose entries the caller could not restore)."""
        self._slots.clear()


class RecycledArrays(_Pool):
    """Per-agent views of ``(n, *shape)`` buffers, reused when provably unreferenced elsewhere.

    With ``names`` (one per row), each buffer also keeps a ``{name: view}`` dict of all its
    rows; it holds the views for good, and the free reference counts include it. Without
    reference counts (``RECYCLING`` off) no slot is kept, so there is no such dict either.
    """

    def __init__(self, n: int, shape: tuple[int, ...], dtype, slots: int = 2,
                 names: list[str] | None = None) -> None:
        super().__init__(slots)
        if names is not None and len(names) != n:
            raise ValueError(f"{len(names)} names for {n} rows")
        self.n, self.shape, self.dtype, self.names = n, tuple(shape), np.dtype(dtype), names

    def _new(self) -> _Slot:
        buffer = np.empty((self.n,) + self.shape, dtype=self.dtype)
        return _Slot(buffer, list(buffer), self.names if RECYCLING else None)

    def take(self) -> tuple[np.ndarray, list[np.ndarray], dict | None]:
        """A ``(n, *shape)`` buffer nobody else references, its per-row views (same order) and its
        ``{name: view}`` dict (None without ``names``; copy it before handing it out).

        The caller overwrites the rows it hands out; their previous contents are garbage.
        """
        slot = self._take()
        return slot.buffer, slot.views, slot.by_name


class RecycledDicts(_Pool):
    """``n`` dicts with the given keys, reused when provably unreferenced elsewhere.

    The caller sets every key of every dict it hands out, then calls ``intact``. A dict
    someone changed before letting go of it is not reused: a removed key shows before the
    caller refills it (fewer keys than ``keys``), an added one after (more keys), and both
    together still leave one too many after the refill. So a reused dict has exactly the
    keys, in the order a new one has them.
    """

    def __init__(self, n: int, keys: tuple[str, ...], slots: int = 2, names: list[str] | None = None) -> None:
        super().__init__(slots)
        if names is not None and len(names) != n:
            raise ValueError(f"{len(names)} names for {n} dicts")
        self.n, self.keys, self.names = n, tuple(keys), names

    def _new(self) -> _Slot:
        dicts = [dict.fromkeys(self.keys) for _ in range(self.n)]
        return _Slot(None, dicts, self.names if RECYCLING else None)

    def _reusable(self, slot: _Slot) -> bool:
        return min(map(len, slot.views), default=len(self.keys)) == len(self.keys)

    def take(self) -> tuple[list[dict], dict | None]:
        """The dicts, and their ``{name: dict}`` mapping as ``RecycledArrays.take`` gives it."""
        slot = self._take()
        return slot.views, slot.by_name

    def intact(self, dicts: list[dict]) -> bool:
        """Whether ``dicts`` (all keys just set) have exactly the keys; if not, the pool starts over."""
        if max(map(len, dicts), default=len(self.keys)) == len(self.keys):
            return True
        self.forget()
        return False
