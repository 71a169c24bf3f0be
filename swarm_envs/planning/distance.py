"""Exact distance-to-goal maps (every cell's shortest distance to a goal) for the environment.

With only two edge weights (1 and sqrt(2)) Dijkstra needs no heap: two FIFO queues, one
per weight class, stay sorted by themselves, so a map costs O(V + E). See
``_kernels.distance_fill``. Every move is reversible, so distances *to* the goal are the
single-source distances *from* it.
"""

from __future__ import annotations

import numpy as np

from swarm_envs.planning import _kernels as K
from swarm_envs.planning.search import as_grid, cell_index, flat_graph


def distance_map(grid, goal) -> np.ndarray:
    """``(H, W)`` float64: exact shortest distance from every cell to ``goal``; ``inf`` on blocked and
    unreachable cells, 0 at the goal. ``grid`` is a GridGraph or a 2-D obstacle array."""
    return distance_maps(grid, [goal], dtype=np.float64)[0]


def distance_maps(grid, goals, dtype=np.float32) -> np.ndarray:
    """``(N, H, W)`` distance maps, one per goal (rows of ``goals``, ``(N, 2)``), in ``dtype``.

    One kernel call computes all maps with shared buffers. ``float32`` (the default) rounds
    the distances to about 7 significant digits; pass ``np.float64`` for the exact values.
    A goal on a blocked or out-of-grid cell raises ``ValueError`` naming it.
    """
    grid = as_grid(grid)
    dtype = np.dtype(dtype)
    if dtype.kind != "f":
        raise ValueError(f"dtype must be a floating type, got {dtype}")
    goals = np.asarray(goals)
    if goals.size == 0:
        goals = goals.reshape(0, 2)
    if goals.ndim != 2 or goals.shape[1] != 2:
        raise ValueError(f"goals must be (N, 2) (row, col) pairs, got shape {goals.shape}")
    flat = np.array([cell_index(grid, g, "goal") for g in goals], dtype=np.int64)
    h, w = grid.shape
    out = np.empty((len(flat), h * w), dtype=dtype)
    if len(flat):
        masks, dflat, costs, _ = flat_graph(grid)
        K.distance_maps_fill(masks, dflat, costs, flat, out)
    return out.reshape(len(flat), h, w)
