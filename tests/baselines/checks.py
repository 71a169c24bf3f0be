"""Independent checks of executed trajectories, shared by the policy tests."""

from __future__ import annotations

import numpy as np

from tests.env.reference import check_joint_step


def trajectory_violations(obstacles: np.ndarray, trajectory: np.ndarray, present: np.ndarray,
                          connectivity: int = 8, corner_cutting: bool = False) -> list[str]:
    """Every rule a recorded trajectory (T+1, N, 2) breaks: collisions, swaps, crossings, illegal moves."""
    problems = []
    h, w = obstacles.shape
    for t in range(1, len(trajectory)):
        before, after = trajectory[t - 1], trajectory[t]
        on = present[t - 1]
        for p in check_joint_step(obstacles, before, after, on):
            problems.append(f"step {t}: {p}")
        for i in np.flatnonzero(on):
            d = after[i] - before[i]
            if np.abs(d).max() > 1 or (connectivity == 4 and d[0] != 0 and d[1] != 0):
                problems.append(f"step {t}: robot {i} jumped {tuple(before[i])} -> {tuple(after[i])}")
            elif d[0] != 0 and d[1] != 0 and not corner_cutting:
                r, c = before[i]
                if obstacles[r + d[0], c] or obstacles[r, c + d[1]]:
                    problems.append(f"step {t}: robot {i} cut a corner at {tuple(before[i])}")
    return problems
