"""Deadlock detection for the waiting controller: a wait-for graph over cells (thesis 4.1, app. B).

Waiting never changes a robot's cells, only its timing, so a robot that waits keeps wanting
the same next cell. Robot ``i`` *waits for* robot ``j`` when ``j`` holds the cell ``i``
wants next. A cell has at most one holder, so every robot has at most one outgoing edge:
the graph is functional and its cycles are found by following pointers, O(N) per step.

Which blockings are permanent (the robots can never move again, whatever the others do)?

* a robot that waits for a robot that never moves again: one resting on its goal in
  ``stay`` mode, or one already deadlocked (the resource is never released -- in the
  Banker's terms of appendix B, a process waits for a resource held by a process that
  never completes);
* a 2-cycle: two waiting robots that want each other's cells (the head-on corridor of
  world 2.5); exchanging cells is a swap, which the environment always refuses;
* a waiter that waits for a permanently blocked robot, transitively.

Cycles of three or more waiting robots are *not* permanent: they can all move at once as a
rotation, which the environment allows, so they are reported but left to the controller.
What the local rules cannot prove, the controller's global rule catches: a step in which
no robot advances repeats forever (the state did not change and the resolution is
deterministic), so all robots still under way are then deadlocked. Both rules are exact
(no false alarms) and the global one bounds the resolution by the total path length.
"""

from __future__ import annotations

import numpy as np


def wait_for_edges(positions: np.ndarray, targets: np.ndarray, waiting: np.ndarray,
                   present: np.ndarray) -> np.ndarray:
    """``holder`` (N,) int64: for each waiting robot the robot on the cell it wants, else -1."""
    positions = np.asarray(positions, dtype=np.int64)
    targets = np.asarray(targets, dtype=np.int64)
    n = len(positions)
    holder = np.full(n, -1, dtype=np.int64)
    if n == 0:
        return holder
    width = int(max(positions[:, 1].max(), targets[:, 1].max())) + 1
    cell_of = {}
    for j in np.flatnonzero(present):
        cell_of[int(positions[j, 0]) * width + int(positions[j, 1])] = int(j)
    for i in np.flatnonzero(np.asarray(waiting, dtype=bool) & np.asarray(present, dtype=bool)):
        j = cell_of.get(int(targets[i, 0]) * width + int(targets[i, 1]), -1)
        holder[i] = j if j != i else -1
    return holder


def cycles(holder: np.ndarray) -> list[list[int]]:
    """The cycles of a functional graph ``i -> holder[i]`` (-1 = no edge), each from its smallest robot."""
    n = len(holder)
    state = np.zeros(n, dtype=np.int8)  # 0 new, 1 on the current walk, 2 finished
    found = []
    for s in range(n):
        if state[s]:
            continue
        walk = []
        v = s
        while v >= 0 and state[v] == 0:
            state[v] = 1
            walk.append(v)
            v = int(holder[v])
        if v >= 0 and state[v] == 1:
            cyc = walk[walk.index(v):]
            k = cyc.index(min(cyc))
            found.append(cyc[k:] + cyc[:k])
        for u in walk:
            state[u] = 2
    return sorted(found)


def permanently_blocked(holder: np.ndarray, waiting: np.ndarray, frozen: np.ndarray) -> np.ndarray:
    """(N,) bool: waiting robots that can never move again (see the module docstring).

    ``frozen`` marks robots that never move again already (resting in stay mode, deadlocked).
    """
    waiting = np.asarray(waiting, dtype=bool)
    stuck = np.zeros(len(holder), dtype=bool)
    for cyc in cycles(holder):
        if len(cyc) == 2 and waiting[cyc].all():
            stuck[cyc] = True
    blocked_by = np.asarray(frozen, dtype=bool) | stuck
    changed = True
    while changed:  # at most N rounds: every round adds a robot or stops
        has = holder >= 0
        new = waiting & ~stuck & has & blocked_by[np.where(has, holder, 0)]
        changed = bool(new.any())
        stuck |= new
        blocked_by |= new
    return stuck
