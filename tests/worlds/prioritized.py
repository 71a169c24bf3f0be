"""A small prioritized space-time A* used only to prove catalog worlds solvable *jointly*.

Single-robot reachability does not show that robots can pass each other (the corridor and
passage worlds exist to make that hard), so the catalog tests plan every robot in turn
around the reservations of the robots before it and replay the plan in the environment.
The planner is deliberately conservative: besides vertex conflicts, swaps and diagonal
crossings it also forbids following (entering a cell its occupant leaves in the same step),
so every plan it returns is valid under the environment's looser rules. Robots stay on
their goal once there ("stay" mode), so a goal is reserved from the arrival time on.
"""

from __future__ import annotations

import heapq

import numpy as np

from swarm_envs import actions
from swarm_envs.planning import GridGraph


def step_distances(grid: GridGraph, goal: tuple[int, int]) -> np.ndarray:
    """Fewest moves from every cell to ``goal`` (BFS over the grid's allowed moves, one array
    operation per ring): an admissible heuristic for arrival time, unlike the weighted maps."""
    masks = grid.move_masks()
    h, w = grid.shape
    far = np.iinfo(np.int64).max
    dist = np.full((h, w), far, dtype=np.int64)
    dist[goal] = 0
    ring = np.zeros((h, w), dtype=bool)
    ring[goal] = True
    level = 0
    while ring.any():
        level += 1
        reached = np.zeros((h + 2, w + 2), dtype=bool)
        for k, (dr, dc) in enumerate(grid.deltas):
            # moves are reversible: a ring cell that may move by delta k is reached from there
            src = ring & masks[:, :, k]
            reached[1 + dr:h + 1 + dr, 1 + dc:w + 1 + dc] |= src
        ring = reached[1:-1, 1:-1] & (dist == far)
        dist[ring] = level
    return dist


class Reservations:
    def __init__(self) -> None:
        self.cells: dict[tuple[int, int, int], int] = {}  # (r, c, t) -> robot
        self.moves: set[tuple[int, int, int, int, int]] = set()  # (r0, c0, r1, c1, t): move at t -> t+1
        self.parked: dict[tuple[int, int], int] = {}  # goal cell -> time from which it stays occupied
        self.last_use: dict[tuple[int, int], int] = {}  # cell -> last time a robot stands on it

    def free(self, r0, c0, r1, c1, t) -> bool:
        """May a robot move from (r0, c0) at time t to (r1, c1) at time t + 1?"""
        if (r1, c1, t + 1) in self.cells or self.parked.get((r1, c1), 1 << 60) <= t + 1:
            return False
        if (r1, c1) != (r0, c0):
            if (r1, c1, t) in self.cells:  # no following: the target must be empty before the step
                return False
            if (r1, c1, r0, c0, t) in self.moves:  # swap
                return False
            if r1 != r0 and c1 != c0 and ((r0, c1, r1, c0, t) in self.moves
                                          or (r1, c0, r0, c1, t) in self.moves):  # diagonal crossing
                return False
        return True

    def add(self, path: list[tuple[int, int]], robot: int) -> None:
        for t, (r, c) in enumerate(path):
            self.cells[(r, c, t)] = robot
            self.last_use[(r, c)] = max(self.last_use.get((r, c), -1), t)
            if t + 1 < len(path):
                self.moves.add((r, c, *path[t + 1], t))
        self.parked[path[-1]] = len(path) - 1


def plan_one(grid, start, goal, reservations: Reservations, horizon: int) -> list[tuple[int, int]] | None:
    dist = step_distances(grid, goal)
    if dist[start] > horizon:
        return None
    dist = dist.tolist()  # plain lists: the search below indexes single cells millions of times
    masks = grid.move_masks().tolist()
    moves = [(0, 0)] + [tuple(int(v) for v in d) for d in grid.deltas]
    allowed = [None] + list(range(len(grid.deltas)))
    earliest = reservations.last_use.get(goal, -1) + 1  # park only after everyone has passed
    start_node = (start[0], start[1], 0)
    parent = {start_node: None}
    frontier = [(dist[start[0]][start[1]], 0, start_node)]
    while frontier:
        _, _, node = heapq.heappop(frontier)
        r, c, t = node
        if (r, c) == goal and t >= earliest:
            path = []
            while node is not None:
                path.append(node[:2])
                node = parent[node]
            return path[::-1]
        if t >= horizon:
            continue
        for (dr, dc), k in zip(moves, allowed, strict=True):
            if k is not None and not masks[r][c][k]:
                continue
            nr, nc = r + dr, c + dc
            nxt = (nr, nc, t + 1)
            if nxt in parent or not reservations.free(r, c, nr, nc, t):
                continue
            parent[nxt] = node
            heapq.heappush(frontier, (t + 1 + dist[nr][nc], -(t + 1), nxt))
    return None


def prioritized_plan(world, connectivity: int = 8, order=None, horizon: int | None = None):
    """Paths (list per robot of (row, col) per step, all padded to one length) or None."""
    grid = GridGraph(world.obstacles, connectivity=connectivity, corner_cutting=False)
    n = world.n_robots
    order = list(range(n)) if order is None else list(order)
    if horizon is None:
        horizon = 4 * (world.rows + world.cols) + 20 * n
    reservations = Reservations()
    # robots not yet planned still stand on their starts at time 0
    paths: dict[int, list[tuple[int, int]]] = {}
    for i in order:
        start = tuple(int(v) for v in world.starts[i])
        goal = tuple(int(v) for v in world.goals[i])
        path = plan_one(grid, start, goal, reservations, horizon)
        if path is None:
            return None
        reservations.add(path, i)
        paths[i] = path
    length = max(len(p) for p in paths.values())
    return [paths[i] + [paths[i][-1]] * (length - len(paths[i])) for i in range(n)]


def plan_any_order(world, connectivity: int = 8):
    """Try deepest-goal-first, the index order and its reverse; the first plan found or None.

    Deepest first (goals farthest along the mean start-to-goal direction plan first) suits
    the group worlds: the far side of the goal formation fills up before the near side
    closes it off.
    """
    n = world.n_robots
    travel = world.goals.mean(axis=0) - world.starts.mean(axis=0)
    depth = world.goals @ travel
    deepest = sorted(range(n), key=lambda i: (-depth[i], i))
    for order in (deepest, list(range(n)), list(range(n))[::-1]):
        paths = prioritized_plan(world, connectivity, order)
        if paths is not None:
            return paths
    return None


def joint_actions(paths, connectivity: int):
    """Per step, the action of every robot that moves it along ``paths``."""
    steps = len(paths[0]) - 1
    return [[actions.action_of_delta(p[t + 1][0] - p[t][0], p[t + 1][1] - p[t][1], connectivity)
             for p in paths] for t in range(steps)]
