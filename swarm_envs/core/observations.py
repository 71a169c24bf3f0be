"""The one place that gathers observations: egocentric windows for all robots at once.

Each robot sees a ``(4, 2r+1, 2r+1)`` float32 window centred on its cell:

| channel | name | meaning |
|---|---|---|
| 0 | obstacles | 1 on blocked cells; cells outside the grid count as blocked |
| 1 | robots | 1 where another robot stands (the robot itself is not marked) |
| 2 | goal | 1 on the robot's own goal; a goal outside the window is projected onto the |
|   |      | window border along the line from the robot to it |
| 3 | shortest path | 1 on the neighbour cells that begin a shortest path to the goal (all of |
|   |               | them on ties); at the goal, 1 on the centre |

Channel 3 comes from the per-world tables (``core.state``): for every robot and cell, a bit
per move that begins a shortest path to the robot's goal (a neighbour starts a shortest path
when the move to it is allowed and ``d(neighbour) + w(move) == d(here)``), one byte per
robot and cell instead of a float32 distance.

All windows are written by one compiled kernel straight into the (L, 4, S, S) array the
environment hands out (one view per agent); padding the obstacle grid by ``r`` makes the
border a plain copy, so the kernel has no bounds checks. The per-robot reference it is
tested against is in ``tests/env/test_throughput_equivalence.py``.
"""

from __future__ import annotations

import numba
import numpy as np

CHANNELS = ("obstacles", "robots", "goal", "shortest_path")


@numba.njit(cache=True, nogil=True)
def _gather(rows, positions, goals, present, padded_obstacles, padded_robots, first_moves, deltas, radius,
            out):
    """Fill ``out[j]`` with the window of robot ``rows[j]``.

    ``padded_robots`` is an all-zero uint8 scratch of the padded grid's shape; it is marked
    with the present robots here and cleared again before returning. Each channel is written
    as one contiguous block (twice as fast as interleaving the four channels).
    """
    size = 2 * radius + 1
    n = positions.shape[0]
    for i in range(n):
        if present[i]:
            padded_robots[positions[i, 0] + radius, positions[i, 1] + radius] = 1
    n_moves = deltas.shape[0]
    for j in range(rows.shape[0]):
        i = rows[j]
        r0 = positions[i, 0]  # the window's top-left corner in padded coordinates
        c0 = positions[i, 1]
        window = out[j]
        window[2] = 0.0
        window[3] = 0.0
        if not present[i]:
            window[0] = 0.0
            window[1] = 0.0
            continue
        for a in range(size):
            for b in range(size):
                window[0, a, b] = padded_obstacles[r0 + a, c0 + b]
        for a in range(size):
            for b in range(size):
                window[1, a, b] = padded_robots[r0 + a, c0 + b]
        window[1, radius, radius] = 0.0
        dr = goals[i, 0] - r0
        dc = goals[i, 1] - c0
        reach = max(abs(dr), abs(dc))
        if reach > radius:
            scale = radius / reach
            window[2, radius + int(np.rint(dr * scale)), radius + int(np.rint(dc * scale))] = 1.0
        else:
            window[2, radius + dr, radius + dc] = 1.0
        if reach == 0:
            window[3, radius, radius] = 1.0
        elif radius >= 1:
            bits = first_moves[i, r0, c0]
            for k in range(n_moves):
                if bits & (1 << k):
                    window[3, radius + deltas[k, 0], radius + deltas[k, 1]] = 1.0
    for i in range(n):
        if present[i]:
            padded_robots[positions[i, 0] + radius, positions[i, 1] + radius] = 0


class ObservationBuilder:
    """Windows of one world: the padded obstacle grid is built once per reset."""

    def __init__(self, obstacles: np.ndarray, radius: int, deltas: np.ndarray,
                 first_moves: np.ndarray) -> None:
        self.radius = radius
        self.size = 2 * radius + 1
        self.shape = (len(CHANNELS), self.size, self.size)
        self._padded_obstacles = np.pad(obstacles.astype(np.uint8), radius, constant_values=1)
        self._padded_robots = np.zeros_like(self._padded_obstacles)
        self._deltas = np.ascontiguousarray(deltas, dtype=np.int64)  # moves without wait; bit k = row k
        self._first_moves = first_moves

    def build(self, positions: np.ndarray, goals: np.ndarray, present: np.ndarray,
              rows: np.ndarray | None = None) -> np.ndarray:
        """(L, 4, S, S) float32 windows of robots ``rows`` (default all; absent robots get all-zero rows)."""
        if rows is None:
            rows = np.arange(len(positions))
        out = np.empty((len(rows),) + self.shape, dtype=np.float32)
        if len(rows):
            _gather(rows, positions, goals, present, self._padded_obstacles, self._padded_robots,
                    self._first_moves, self._deltas, self.radius, out)
        return out
