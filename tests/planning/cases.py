"""The random grids every reference test runs on: 5 sizes x 4 densities x 2 connectivities x
corner cutting on/off x 3 seeds = 240 grids, each with a few start/goal queries."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from swarm_envs.planning import GridGraph
from tests.planning import reference as ref

SIZES = [(4, 4), (7, 11), (16, 16), (23, 31), (40, 40)]
DENSITIES = [0.0, 0.15, 0.3, 0.45]
SEEDS = range(3)
QUERIES = 4
FAMILIES = [
    (h, w, d, conn, cc)
    for (h, w) in SIZES
    for d in DENSITIES
    for conn in (4, 8)
    for cc in (False, True)
    if not (conn == 4 and cc)  # corner cutting means nothing without diagonals: a 4-conn repeat instead
] + [(h, w, d, 4, False) for (h, w) in SIZES for d in DENSITIES]


@dataclass(frozen=True)
class Case:
    label: str
    blocked: np.ndarray
    connectivity: int
    corner_cutting: bool
    grid: GridGraph
    queries: tuple  # ((start, goal, optimal cost or inf), ...)
    graph: object  # scipy csr matrix


def family_id(family) -> str:
    h, w, d, conn, cc = family
    return f"{h}x{w}-d{d}-c{conn}{'-cut' if cc else ''}"


@functools.cache
def cases(family_index: int) -> tuple[Case, ...]:
    h, w, d, conn, cc = FAMILIES[family_index]
    out = []
    for seed in SEEDS:
        # the repeated 4-connected families get other seeds, so they are new grids
        rng = np.random.default_rng([family_index, seed, h, w, int(d * 100)])
        blocked = ref.random_blocked(rng, h, w, d)
        free = ref.free_cells(blocked)
        if len(free) == 0:
            blocked[0, 0] = False
            free = ref.free_cells(blocked)
        graph = ref.scipy_graph(blocked, conn, cc)
        queries = []
        for _ in range(QUERIES):
            s = free[rng.integers(len(free))]
            t = free[rng.integers(len(free))]
            dist = ref.scipy_distances(graph, blocked.shape, s)
            queries.append(((int(s[0]), int(s[1])), (int(t[0]), int(t[1])), float(dist[t[0], t[1]])))
        label = f"{family_id(FAMILIES[family_index])}-seed{seed}"
        out.append(Case(label, blocked, conn, cc, GridGraph(blocked, conn, cc), tuple(queries), graph))
    return tuple(out)


def n_grids() -> int:
    return len(FAMILIES) * len(SEEDS)
