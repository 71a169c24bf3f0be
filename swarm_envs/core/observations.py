"""The one place that gathers observations: egocentric windows for all robots at once.

Each robot sees a ``(4, 2r+1, 2r+1)`` float32 window centred on its cell:

| channel | name | meaning |
|---|---|---|
| 0 | obstacles | 1 on blocked cells; cells outside the grid count as blocked |
| 1 | robots | 1 where another robot stands (the robot itself is not marked) |
| 2 | goal | 1 on the robot's own goal; a goal outside the window is projected onto the window border along the line from the robot to it |
| 3 | shortest path | 1 on the neighbour cells that begin a shortest path to the goal (all of them on ties); at the goal, 1 on the centre |

Channel 3 is read from the robot's distance map (exact shortest distances to its goal,
computed once per reset): a neighbour starts a shortest path when the move to it is allowed
and ``d(neighbour) + w(move) == d(here)``. Windows are gathered with one fancy-indexing call
per channel over all robots; there is no per-robot Python loop.
"""

from __future__ import annotations

import numpy as np

CHANNELS = ("obstacles", "robots", "goal", "shortest_path")
_TOL = 1e-3  # edge weights differ by >= 0.41, float32 distances are exact to ~1e-4 on any grid we build


class ObservationBuilder:
    def __init__(self, obstacles: np.ndarray, radius: int, deltas: np.ndarray, costs: np.ndarray,
                 move_masks: np.ndarray) -> None:
        self.radius = radius
        self.size = 2 * radius + 1
        self.shape = (len(CHANNELS), self.size, self.size)
        self._padded_obstacles = np.pad(obstacles.astype(np.float32), radius, constant_values=1.0)
        self._offsets = np.arange(-radius, radius + 1)
        self._deltas = np.asarray(deltas, dtype=np.int64)  # moves without wait
        self._costs = np.asarray(costs, dtype=np.float32)
        self._move_masks = move_masks
        h, w = obstacles.shape
        self._padded_robots = np.zeros((h + 2 * radius, w + 2 * radius), dtype=np.float32)

    def build(self, positions: np.ndarray, goals: np.ndarray, present: np.ndarray,
              distance_maps: np.ndarray) -> np.ndarray:
        """(N, 4, S, S) float32 windows for every robot (rows of absent robots are all-zero but obstacles)."""
        n = len(positions)
        r = self.radius
        obs = np.zeros((n,) + self.shape, dtype=np.float32)
        if n == 0:
            return obs
        rows = positions[:, 0, None] + self._offsets + r  # padded coordinates, (N, S)
        cols = positions[:, 1, None] + self._offsets + r
        rr, cc = rows[:, :, None], cols[:, None, :]
        obs[:, 0] = self._padded_obstacles[rr, cc]

        robots = self._padded_robots
        robots.fill(0.0)
        here = positions[present]
        robots[here[:, 0] + r, here[:, 1] + r] = 1.0
        obs[:, 1] = robots[rr, cc]
        obs[:, 1, r, r] = 0.0

        idx = np.arange(n)
        rel = goals - positions
        reach = np.abs(rel).max(axis=1)
        scale = np.where(reach > r, r / np.maximum(reach, 1), 1.0)
        proj = np.rint(rel * scale[:, None]).astype(np.int64)
        obs[idx, 2, proj[:, 0] + r, proj[:, 1] + r] = 1.0

        if r >= 1:
            self._shortest_path_channel(obs, positions, distance_maps)
        at_goal = reach == 0
        obs[at_goal, 3, r, r] = 1.0
        obs[~present] = 0.0
        return obs

    def _shortest_path_channel(self, obs: np.ndarray, positions: np.ndarray, dmaps: np.ndarray) -> None:
        n = len(positions)
        h, w = dmaps.shape[1:]
        idx = np.arange(n)
        d_here = dmaps[idx, positions[:, 0], positions[:, 1]]
        nb = positions[:, None, :] + self._deltas[None, :, :]  # (N, K, 2)
        nr = np.clip(nb[:, :, 0], 0, h - 1)
        nc = np.clip(nb[:, :, 1], 0, w - 1)
        d_nb = dmaps[idx[:, None], nr, nc]
        allowed = self._move_masks[positions[:, 0], positions[:, 1]]  # (N, K)
        on_path = allowed & (np.abs(d_nb + self._costs[None, :] - d_here[:, None]) < _TOL)
        on_path &= np.isfinite(d_here)[:, None]
        ii, kk = np.nonzero(on_path)
        r = self.radius
        obs[ii, 3, self._deltas[kk, 0] + r, self._deltas[kk, 1] + r] = 1.0
