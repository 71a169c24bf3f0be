"""Episode metrics, accumulated per step with array operations.

Definitions (all robots counted, in both ``on_goal`` modes):

- ``success``: every robot stands on (or, in "finish" mode, has reached) its goal.
- ``isr``: individual success rate, the share of robots on their goal at the end.
- ``sum_of_costs`` (MAPF convention): per robot, the number of steps after which it never
  leaves its goal again; a robot that ends off its goal costs the episode length.
- ``makespan``: the largest of those per-robot costs.
- ``path_length`` (thesis metric): 1 per straight move, sqrt(2) per diagonal move executed.
- ``lower_bound``: sum over robots of the single-robot shortest-path length from start to
  goal, in the same units as ``path_length`` (it ignores the other robots).
- ``waits``: wait actions chosen by robots that were off their goal.
- ``refusals``: moves the environment refused (static or conflict).
- ``steps``: steps taken in the episode.
"""

from __future__ import annotations

import numpy as np


class EpisodeMetrics:
    def __init__(self, n_robots: int, lower_bound: float) -> None:
        self.n = n_robots
        self.lower_bound = float(lower_bound)
        self.steps = 0
        self.arrival = np.full(n_robots, -1, dtype=np.int64)  # step after which the robot stays on its goal
        self.path_length = np.zeros(n_robots, dtype=np.float64)
        self.moves = np.zeros(n_robots, dtype=np.int64)
        self.waits = np.zeros(n_robots, dtype=np.int64)
        self.refusals = np.zeros(n_robots, dtype=np.int64)

    def start(self, at_goal: np.ndarray) -> None:
        self.arrival[at_goal] = 0

    def record(self, acted: np.ndarray, waited: np.ndarray, moved: np.ndarray, move_cost: np.ndarray,
               refused: np.ndarray, at_goal_after: np.ndarray) -> None:
        """One step. ``acted``: robots on the grid this step; the rest are masks over all robots."""
        self.steps += 1
        self.path_length += np.where(moved, move_cost, 0.0)
        self.moves += moved
        self.waits += waited & acted
        self.refusals += refused
        arrived = acted & at_goal_after & (self.arrival < 0)
        self.arrival[arrived] = self.steps
        left = acted & ~at_goal_after
        self.arrival[left] = -1

    def summary(self, done: np.ndarray) -> dict:
        """``done``: robots on their goal (or finished) at the end of the episode."""
        costs = np.where(done & (self.arrival >= 0), self.arrival, self.steps)
        return {
            "success": bool(done.all()),
            "isr": float(done.mean()) if self.n else 1.0,
            "makespan": int(costs.max()) if self.n else 0,
            "sum_of_costs": int(costs.sum()),
            "path_length": float(self.path_length.sum()),
            "lower_bound": self.lower_bound,
            "waits": int(self.waits.sum()),
            "refusals": int(self.refusals.sum()),
            "moves": int(self.moves.sum()),
            "steps": int(self.steps),
        }
