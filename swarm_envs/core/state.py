"""What a reset needs, computed once per world and reused while the world stays the same.

A fixed-world environment pays for its distance maps and move masks once; a generator spec
draws a new world each reset and pays each time. The maps are (N, H, W) float32: 4 bytes per
robot per cell (256 MiB for 1,024 robots on 256 x 256), the environment's largest buffer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_envs.planning.grid import GridGraph
from swarm_envs.worlds.world import World, WorldError


@dataclass(frozen=True)
class WorldTables:
    world: World
    grid: GridGraph
    move_masks: np.ndarray  # (H, W, n_moves) bool
    distance_maps: np.ndarray  # (N, H, W) float32, distance to each robot's goal
    start_distances: np.ndarray  # (N,) float64, single-robot shortest path lengths

    @classmethod
    def build(cls, world: World, connectivity: int, corner_cutting: bool) -> WorldTables:
        from swarm_envs.planning import distance_maps

        grid = GridGraph(world.obstacles, connectivity=connectivity, corner_cutting=corner_cutting)
        dmaps = distance_maps(grid, world.goals, dtype=np.float32)
        start_d = dmaps[np.arange(world.n_robots), world.starts[:, 0], world.starts[:, 1]].astype(np.float64)
        bad = np.flatnonzero(~np.isfinite(start_d))
        if bad.size:
            i = int(bad[0])
            raise WorldError(
                f"world {world.name!r}: robot {i} cannot reach its goal {tuple(map(int, world.goals[i]))} "
                f"from its start {tuple(map(int, world.starts[i]))} "
                f"({connectivity}-connected, corner cutting {'on' if corner_cutting else 'off'})"
            )
        dmaps.setflags(write=False)
        return cls(world, grid, grid.move_masks(), dmaps, start_d)


class TablesCache:
    """Keeps the tables of the most recent worlds (by content), so fixed worlds pay once."""

    def __init__(self, size: int = 2) -> None:
        self.size = size
        self._entries: dict[tuple, WorldTables] = {}

    def get(self, world: World, connectivity: int, corner_cutting: bool) -> WorldTables:
        key = (world, connectivity, corner_cutting)
        tables = self._entries.pop(key, None)
        if tables is None:
            tables = WorldTables.build(world, connectivity, corner_cutting)
        self._entries[key] = tables
        while len(self._entries) > self.size:
            self._entries.pop(next(iter(self._entries)))
        return tables
