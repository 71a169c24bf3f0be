"""An independent reference for the planners: the grid graph rebuilt edge by edge for scipy.

Nothing here reads ``GridGraph.move_masks`` or the action table, so a wrong mask, a wrong
delta or a wrong corner rule in the package shows up as a disagreement with scipy instead of
being copied into the reference.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra as sp_dijkstra

STRAIGHT = [(-1, 0), (1, 0), (0, -1), (0, 1)]
DIAGONAL = [(-1, -1), (-1, 1), (1, -1), (1, 1)]


def free_at(blocked: np.ndarray, r: int, c: int) -> bool:
    h, w = blocked.shape
    return 0 <= r < h and 0 <= c < w and not blocked[r, c]


def step_ok(blocked: np.ndarray, a, b, connectivity: int, corner_cutting: bool) -> bool:
    """The environment's move rule, written out: one king step (rook step in 4-connectivity)
    between free cells; a diagonal without corner cutting needs both side cells free."""
    (r0, c0), (r1, c1) = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
    dr, dc = r1 - r0, c1 - c0
    if (dr, dc) not in STRAIGHT and (connectivity == 4 or (dr, dc) not in DIAGONAL):
        return False
    if not (free_at(blocked, r0, c0) and free_at(blocked, r1, c1)):
        return False
    if dr and dc and not corner_cutting:
        return free_at(blocked, r0 + dr, c0) and free_at(blocked, r0, c0 + dc)
    return True


def scipy_graph(blocked: np.ndarray, connectivity: int, corner_cutting: bool) -> csr_matrix:
    h, w = blocked.shape
    rows, cols, weights = [], [], []
    moves = STRAIGHT + (DIAGONAL if connectivity == 8 else [])
    for r in range(h):
        for c in range(w):
            for dr, dc in moves:
                if step_ok(blocked, (r, c), (r + dr, c + dc), connectivity, corner_cutting):
                    rows.append(r * w + c)
                    cols.append((r + dr) * w + c + dc)
                    weights.append(math.hypot(dr, dc))
    return csr_matrix((weights, (rows, cols)), shape=(h * w, h * w))


def scipy_distances(graph: csr_matrix, shape, source) -> np.ndarray:
    """(H, W) distances from ``source``; scipy reports inf for unreachable and blocked cells."""
    w = shape[1]
    return sp_dijkstra(graph, directed=True, indices=int(source[0]) * w + int(source[1])).reshape(shape)


def checked_cost(blocked: np.ndarray, path: np.ndarray, connectivity: int, corner_cutting: bool) -> float:
    """Cost of a path after checking every step; AssertionError names the first bad step."""
    path = np.asarray(path)
    assert path.ndim == 2 and path.shape[1] == 2, f"path has shape {path.shape}"
    assert np.issubdtype(path.dtype, np.integer), f"path dtype {path.dtype}"
    for r, c in path:
        assert free_at(blocked, int(r), int(c)), f"path visits blocked or outside cell {(r, c)}"
    total = 0.0
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert step_ok(blocked, a, b, connectivity, corner_cutting), f"illegal step {tuple(a)} -> {tuple(b)}"
        total += math.sqrt(2.0) if (a[0] != b[0] and a[1] != b[1]) else 1.0
    return total


def random_blocked(rng: np.random.Generator, h: int, w: int, density: float) -> np.ndarray:
    return rng.random((h, w)) < density


def free_cells(blocked: np.ndarray) -> np.ndarray:
    return np.argwhere(~blocked)
