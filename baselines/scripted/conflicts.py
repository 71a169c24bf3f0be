"""Time-indexed plans and the conflicts the environment forbids between them (thesis ch. 4).

The controller of the thesis "groups all the received paths into one large matrix and
compares the robots' paths with each other". Here that matrix is an ``(N, T, 2)`` array of
cells; row ``t`` is where every robot stands after ``t`` steps. A robot that has arrived
rests on its goal (``on_goal="stay"``) or leaves the grid (``on_goal="finish"``), exactly as
the environment treats it, so the matrix predicts the environment move for move.

The transition ``t-1 -> t`` is checked with the rules of ``swarm_envs.core.dynamics``, among
the robots on the grid at ``t-1`` (the ones the environment lets act in that step):

* ``vertex``: two robots in one cell at ``t`` (this includes entering the cell of a robot
  that stands still, which the environment refuses);
* ``rest``: a vertex conflict with a robot that already rests on its goal (stay mode) --
  kept apart because waiting cannot resolve it: the resting robot never moves again;
* ``swap``: two robots exchange cells;
* ``crossing``: two diagonal moves through the same 2x2 block, along its two diagonals.

Following a robot that leaves its cell in the same step is allowed, as in the environment.
The search is vectorized by sorting keys rather than comparing all pairs: a vertex conflict
is a repeated ``(t, cell)`` key, a swap or crossing a repeated ``(t, before + after)`` key
(two moves between neighbouring cells have the same midpoint only if they are the same
edge, either way, or the two diagonals of one block; the same edge the same way means both
robots stood in one cell, a vertex conflict of the row before, and is not counted again), so
the cost is O(N T log(N T)).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

VERTEX, REST, SWAP, CROSSING = "vertex", "rest", "swap", "crossing"
KINDS = (VERTEX, REST, SWAP, CROSSING)
ON_GOAL_MODES = ("stay", "finish")


@dataclass(frozen=True)
class PlanStack:
    """A set of paths as one time-indexed matrix.

    ``positions`` (N, T, 2) int64 cells; ``present`` (N, T) bool, on the grid at time t (in
    finish mode False from the arrival on, as ``env.present`` after that step); ``arrival``
    (N,) int64, the time each path reaches its last cell (its length minus one).
    """

    positions: np.ndarray
    present: np.ndarray
    arrival: np.ndarray
    on_goal: str = "stay"

    @property
    def n_robots(self) -> int:
        return int(self.positions.shape[0])

    @property
    def horizon(self) -> int:
        """Number of time rows T (the makespan is ``T - 1`` when nothing is padded beyond)."""
        return int(self.positions.shape[1])

    @property
    def makespan(self) -> int:
        return int(self.arrival.max()) if self.arrival.size else 0


def stack_paths(paths: Sequence[np.ndarray], on_goal: str = "stay", horizon: int | None = None,
                present_at_start: np.ndarray | None = None) -> PlanStack:
    """Stack per-robot paths (each (T_i, 2), start first) into a :class:`PlanStack`.

    ``horizon`` pads to at least that many rows. ``present_at_start`` marks robots that are
    not on the grid at all (finish mode, already arrived); their path is their one cell.
    """
    if on_goal not in ON_GOAL_MODES:
        raise ValueError(f"on_goal must be one of {ON_GOAL_MODES}, got {on_goal!r}")
    n = len(paths)
    arrays = []
    for i, p in enumerate(paths):
        a = np.asarray(p, dtype=np.int64)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) == 0:
            raise ValueError(f"path of robot {i} must be a non-empty (T, 2) array, got shape {a.shape}")
        arrays.append(a)
    arrival = np.array([len(a) - 1 for a in arrays], dtype=np.int64)
    t_rows = int(arrival.max()) + 1 if n else 1
    if horizon is not None:
        t_rows = max(t_rows, int(horizon))
    positions = np.zeros((n, t_rows, 2), dtype=np.int64)
    for i, a in enumerate(arrays):
        positions[i, : len(a)] = a
        positions[i, len(a):] = a[-1]
    times = np.arange(t_rows)
    if on_goal == "stay":
        present = np.ones((n, t_rows), dtype=bool)
    else:
        present = times[None, :] < arrival[:, None]
    if present_at_start is not None:
        present &= np.asarray(present_at_start, dtype=bool)[:, None]
    return PlanStack(positions, present, arrival, on_goal)


@dataclass(frozen=True)
class Conflict:
    """One forbidden pair in the transition ``time - 1 -> time``; ``a < b`` are robot indices.

    ``cells`` are the cells ``a`` and ``b`` occupy at ``time`` in the plan (for a vertex
    conflict both are the shared cell; for a swap each is the other's former cell).
    ``resting`` is the robot that rests on its goal in a ``rest`` conflict, else -1.
    """

    kind: str
    time: int
    a: int
    b: int
    cells: tuple[tuple[int, int], tuple[int, int]]
    resting: int = -1

    @property
    def robots(self) -> tuple[int, int]:
        return (self.a, self.b)


def transition_conflicts(before: np.ndarray, after: np.ndarray, acting: np.ndarray,
                         resting: np.ndarray | None = None,
                         times: np.ndarray | None = None) -> list[Conflict]:
    """Conflicts of one or many transitions.

    ``before``/``after`` (S, N, 2) or (N, 2) cells, ``acting`` (S, N) or (N,) bool (robots on
    the grid that take part), ``resting`` the same shape, robots resting on their goal
    (stationary forever), ``times`` (S,) the time label of each transition (its ``after``
    row; default 1..S). Returns conflicts sorted by (time, a, b, kind).
    """
    before = np.asarray(before, dtype=np.int64)
    after = np.asarray(after, dtype=np.int64)
    single = before.ndim == 2
    if single:
        before, after = before[None], after[None]
        acting = np.asarray(acting, dtype=bool)[None]
        resting = None if resting is None else np.asarray(resting, dtype=bool)[None]
    acting = np.asarray(acting, dtype=bool)
    s, n = acting.shape
    if before.shape != (s, n, 2) or after.shape != (s, n, 2):
        raise ValueError(f"before/after must be (S, N, 2) = {(s, n, 2)}, "
                         f"got {before.shape} and {after.shape}")
    if resting is None:
        resting = np.zeros((s, n), dtype=bool)
    if times is None:
        times = np.arange(1, s + 1)
    times = np.asarray(times, dtype=np.int64)
    if s == 0 or n < 2:
        return []
    found: list[Conflict] = []
    span = int(max(before[..., 1].max(), after[..., 1].max())) + 2
    step_idx, robot_idx = np.nonzero(acting)

    # Vertex (and rest): repeated (step, cell) among acting robots.
    cell = after[step_idx, robot_idx]
    rows = int(max(before[..., 0].max(), after[..., 0].max())) + 2
    key = step_idx * (rows * span) + cell[:, 0] * span + cell[:, 1]
    for grp in _groups(key):
        for x in range(len(grp)):
            for y in range(x + 1, len(grp)):
                k, m = grp[x], grp[y]
                st = int(step_idx[k])
                i, j = sorted((int(robot_idx[k]), int(robot_idx[m])))
                rest_i, rest_j = bool(resting[st, i]), bool(resting[st, j])
                c = (int(after[st, i, 0]), int(after[st, i, 1]))
                kind, who = VERTEX, -1
                if rest_i or rest_j:
                    kind, who = REST, (i if rest_i else j)
                found.append(Conflict(kind, int(times[st]), i, j, (c, c), who))

    # Swaps and crossings: repeated (step, before + after) among acting movers.
    b = before[step_idx, robot_idx]
    moving = np.any(cell != b, axis=1)
    if moving.sum() >= 2:
        mid = b[moving] + cell[moving]
        st_m, rb_m = step_idx[moving], robot_idx[moving]
        mspan = 2 * span + 1
        mkey = st_m * ((2 * rows + 1) * mspan) + mid[:, 0] * mspan + mid[:, 1]
        for grp in _groups(mkey):
            for x in range(len(grp)):
                for y in range(x + 1, len(grp)):
                    st = int(st_m[grp[x]])
                    i, j = sorted((int(rb_m[grp[x]]), int(rb_m[grp[y]])))
                    if np.array_equal(before[st, i], before[st, j]):
                        continue  # the same move twice: already a vertex conflict one row earlier
                    swap = bool(np.all(after[st, i] == before[st, j]))
                    ci = (int(after[st, i, 0]), int(after[st, i, 1]))
                    cj = (int(after[st, j, 0]), int(after[st, j, 1]))
                    found.append(Conflict(SWAP if swap else CROSSING, int(times[st]), i, j, (ci, cj)))
    found.sort(key=lambda c: (c.time, c.a, c.b, KINDS.index(c.kind)))
    return found


def _groups(key: np.ndarray) -> list[np.ndarray]:
    """Index groups of equal keys with at least two members, in key order."""
    if key.size < 2:
        return []
    order = np.argsort(key, kind="stable")
    sk = key[order]
    same = sk[1:] == sk[:-1]
    if not same.any():
        return []
    starts = np.flatnonzero(np.concatenate(([True], ~same)))
    ends = np.concatenate((starts[1:], [len(sk)]))
    return [order[s:e] for s, e in zip(starts, ends, strict=True) if e - s >= 2]


def find_conflicts(stack: PlanStack, t_from: int = 1, t_to: int | None = None) -> list[Conflict]:
    """Every forbidden pair of the stacked plan in the transitions ``t_from .. t_to`` (after-rows)."""
    t_rows = stack.horizon
    t_to = t_rows - 1 if t_to is None else min(int(t_to), t_rows - 1)
    t_from = max(int(t_from), 1)
    if t_to < t_from:
        return []
    ts = np.arange(t_from, t_to + 1)
    before = np.transpose(stack.positions[:, ts - 1], (1, 0, 2))
    after = np.transpose(stack.positions[:, ts], (1, 0, 2))
    acting = stack.present[:, ts - 1].T
    if stack.on_goal == "stay":
        resting = (ts[:, None] - 1) >= stack.arrival[None, :]
    else:
        resting = np.zeros_like(acting)
    return transition_conflicts(before, after, acting, resting, ts)


def count_by_kind(conflicts: Sequence[Conflict]) -> dict[str, int]:
    return {k: sum(1 for c in conflicts if c.kind == k) for k in KINDS}
