"""Every planner against scipy.sparse.csgraph on 240 random grids (see ``cases.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_envs.planning import astar, bidirectional_astar, dijkstra, distance_map, distance_maps
from tests.planning import reference as ref
from tests.planning.cases import FAMILIES, cases, family_id, n_grids

FAMILY_IDS = [family_id(f) for f in FAMILIES]
RTOL = 1e-12


def test_enough_grids():
    assert n_grids() >= 200
    assert {f[3] for f in FAMILIES} == {4, 8} and {f[4] for f in FAMILIES} == {False, True}


def admissible(connectivity: int) -> list[str]:
    # manhattan overestimates a diagonal step (2 > sqrt 2), so it is admissible only in 4-connectivity
    return ["octile", "euclidean", "chebyshev"] + (["manhattan"] if connectivity == 4 else [])


def optimal_variants(connectivity: int):
    """(name, call) for every variant that promises an optimal cost."""
    out = [
        ("dijkstra-heap", lambda g, s, t: dijkstra(g, s, t, queue="heap")),
        ("dijkstra-array", lambda g, s, t: dijkstra(g, s, t, queue="array")),
    ]
    for h in admissible(connectivity):
        for q in ("heap", "array"):
            for a in (0.0, 0.2, 0.5):
                out.append((f"astar-{q}-{h}-a{a}", lambda g, s, t, q=q, h=h, a=a: astar(g, s, t, q, h, a)))
        out.append((f"bidirectional-{h}", lambda g, s, t, h=h: bidirectional_astar(g, s, t, heuristic=h)))
    return out


def check_result(case, name, res, start, goal, optimal):
    where = f"{case.label} {name} {start}->{goal}"
    if math.isinf(optimal):
        assert not res.found, f"{where}: found a path to an unreachable goal"
        assert res.path.shape == (0, 2), f"{where}: path {res.path.shape} for an unreachable goal"
        assert math.isinf(res.cost) and res.steps == 0, where
        return
    assert res.found, f"{where}: no path, scipy finds cost {optimal}"
    ends = (tuple(res.path[0]), tuple(res.path[-1]))
    assert ends == (start, goal), f"{where}: endpoints {ends}"
    walked = ref.checked_cost(case.blocked, res.path, case.connectivity, case.corner_cutting)
    assert walked == res.cost, f"{where}: reported {res.cost}, walked {walked}"  # same summation order
    assert res.steps == len(res.path) - 1
    assert 0 < res.expanded <= res.generated or (start == goal and res.expanded <= 1), where
    assert res.seconds >= 0.0


@pytest.mark.parametrize("fi", range(len(FAMILIES)), ids=FAMILY_IDS)
def test_optimal_variants_match_scipy(fi):
    for case in cases(fi):
        variants = optimal_variants(case.connectivity)
        for start, goal, optimal in case.queries:
            for name, call in variants:
                res = call(case.grid, start, goal)
                check_result(case, name, res, start, goal, optimal)
                if res.found:
                    assert res.cost == pytest.approx(optimal, rel=RTOL), (
                        f"{case.label} {name} {start}->{goal}: cost {res.cost}, optimal {optimal}")


@pytest.mark.parametrize("fi", range(len(FAMILIES)), ids=FAMILY_IDS)
def test_astar_expands_no_more_than_dijkstra(fi):
    for case in cases(fi):
        for start, goal, _ in case.queries:
            for queue in ("heap", "array"):
                dij = dijkstra(case.grid, start, goal, queue=queue)
                for h in admissible(case.connectivity):
                    ast = astar(case.grid, start, goal, queue=queue, heuristic=h, a=0.5)
                    assert ast.expanded <= dij.expanded, (
                        f"{case.label} {queue} {h} {start}->{goal}: A* expanded {ast.expanded} > "
                        f"Dijkstra {dij.expanded}")
                    if ast.found:  # every cell on the path was expanded (the goal's pop included)
                        assert ast.expanded >= len(ast.path)


@pytest.mark.parametrize("fi", range(len(FAMILIES)), ids=FAMILY_IDS)
def test_weighted_astar_bound(fi):
    for case in cases(fi):
        for start, goal, optimal in case.queries:
            for queue in ("heap", "array"):
                for a in (0.6, 0.75, 0.9):
                    res = astar(case.grid, start, goal, queue=queue, a=a)
                    check_result(case, f"astar-{queue}-a{a}", res, start, goal, optimal)
                    if res.found:
                        bound = a / (1 - a) * optimal
                        assert res.cost <= bound * (1 + RTOL), (
                            f"{case.label} a={a} {start}->{goal}: {res.cost} > {bound}")
                        assert res.cost >= optimal * (1 - RTOL)
                # greedy best-first: no cost bound, but complete and valid
                res = astar(case.grid, start, goal, queue=queue, a=1.0)
                check_result(case, f"astar-{queue}-a1", res, start, goal, optimal)


@pytest.mark.parametrize("fi", range(len(FAMILIES)), ids=FAMILY_IDS)
def test_distance_map_matches_scipy(fi):
    for case in cases(fi):
        goals = np.array([q[1] for q in case.queries[:2]])
        maps32 = distance_maps(case.grid, goals)
        assert maps32.shape == (len(goals), *case.blocked.shape) and maps32.dtype == np.float32
        for i, goal in enumerate(goals):
            # distances *to* the goal: single-source on the reversed graph, not assuming symmetry
            expect = ref.scipy_distances(case.graph.T.tocsr(), case.blocked.shape, goal)
            got = distance_map(case.grid, goal)
            assert got.dtype == np.float64
            np.testing.assert_allclose(got, expect, rtol=RTOL, err_msg=f"{case.label} goal {tuple(goal)}")
            np.testing.assert_array_equal(maps32[i], got.astype(np.float32))
