"""Planner behaviour beyond optimal costs: tie rules, unreachable goals, bad input, dispatch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_envs.planning import (
    GridGraph,
    SearchResult,
    astar,
    bidirectional_astar,
    dijkstra,
    distance_map,
    distance_maps,
    plan,
)
from tests.planning import reference as ref

ALL = {
    "dijkstra-heap": lambda g, s, t: dijkstra(g, s, t, queue="heap"),
    "dijkstra-array": lambda g, s, t: dijkstra(g, s, t, queue="array"),
    "astar-heap": lambda g, s, t: astar(g, s, t, queue="heap"),
    "astar-array": lambda g, s, t: astar(g, s, t, queue="array"),
    "astar-heap-a0.8": lambda g, s, t: astar(g, s, t, queue="heap", a=0.8),
    "astar-heap-greedy": lambda g, s, t: astar(g, s, t, queue="heap", a=1.0),
    "astar-array-greedy": lambda g, s, t: astar(g, s, t, queue="array", a=1.0),
    "bidirectional": lambda g, s, t: bidirectional_astar(g, s, t),
}


def walled_grid(connectivity=8, corner_cutting=False) -> GridGraph:
    blocked = np.zeros((6, 7), dtype=bool)
    blocked[:, 3] = True  # a full wall: the right half is unreachable from the left
    return GridGraph(blocked, connectivity, corner_cutting)


@pytest.mark.parametrize("name", sorted(ALL))
@pytest.mark.parametrize("connectivity", [4, 8])
def test_unreachable_goal_is_not_found(name, connectivity):
    res = ALL[name](walled_grid(connectivity), (2, 0), (4, 6))
    assert isinstance(res, SearchResult)
    assert not res.found and res.path.shape == (0, 2) and math.isinf(res.cost) and res.steps == 0
    # the search closed the whole reachable side (18 cells) before giving up, not more
    assert 0 < res.expanded <= 18 * (2 if name == "bidirectional" else 1)


@pytest.mark.parametrize("name", sorted(ALL))
def test_diagonal_gap_needs_corner_cutting(name):
    # two free cells touching only at a corner: an edge only when corners may be cut
    blocked = np.array([[0, 1], [1, 0]], dtype=bool)
    assert not ALL[name](GridGraph(blocked, 8, False), (0, 0), (1, 1)).found
    res = ALL[name](GridGraph(blocked, 8, True), (0, 0), (1, 1))
    assert res.found and res.cost == pytest.approx(math.sqrt(2)) and len(res.path) == 2
    assert not ALL[name](GridGraph(blocked, 4, True), (0, 0), (1, 1)).found


@pytest.mark.parametrize("name", sorted(ALL))
def test_start_equals_goal(name):
    res = ALL[name](GridGraph(np.zeros((3, 3), dtype=bool)), (1, 1), (1, 1))
    assert res.found and res.cost == 0.0 and res.path.tolist() == [[1, 1]] and res.steps == 0


def test_documented_tie_rules_on_an_empty_grid():
    """(0,0) -> (1,2) on an empty 3x3 8-connected grid has two optimal paths, E+SE and SE+E.

    heap A* breaks the f tie between E (h = 1+(sqrt2-1)) and SE (h = 1) by the smaller h, so it
    goes SE first. Dijkstra (heap: insertion order; array: first row-major minimum) reaches
    (1,2) first from (0,1) and keeps that parent because the later equal cost is no strict
    improvement.
    """
    g = GridGraph(np.zeros((3, 3), dtype=bool))
    assert astar(g, (0, 0), (1, 2)).path.tolist() == [[0, 0], [1, 1], [1, 2]]
    assert astar(g, (0, 0), (1, 2)).expanded == 3
    assert dijkstra(g, (0, 0), (1, 2), queue="heap").path.tolist() == [[0, 0], [0, 1], [1, 2]]
    assert dijkstra(g, (0, 0), (1, 2), queue="array").path.tolist() == [[0, 0], [0, 1], [1, 2]]


@pytest.mark.parametrize("name", sorted(ALL))
def test_ties_are_deterministic(name):
    rng = np.random.default_rng(7)
    blocked = ref.random_blocked(rng, 30, 30, 0.15)
    blocked[0, 0] = blocked[29, 29] = blocked[0, 29] = False
    first = ALL[name](GridGraph(blocked), (0, 0), (29, 29))
    # another query in between must not leak state into the next one; a fresh graph gives the same
    ALL[name](GridGraph(blocked), (0, 29), (29, 29))
    again = ALL[name](GridGraph(blocked.copy()), (0, 0), (29, 29))
    assert first.found and np.array_equal(first.path, again.path)
    assert (first.cost, first.expanded, first.generated) == (again.cost, again.expanded, again.generated)


def test_expanded_counts_on_an_open_corridor():
    g = GridGraph(np.zeros((1, 10), dtype=bool), connectivity=4)
    # A* with the exact heuristic walks straight: 10 cells expanded, 10 generated
    res = astar(g, (0, 0), (0, 9), heuristic="manhattan")
    assert (res.expanded, res.generated, res.steps, res.cost) == (10, 10, 9, 9.0)
    # Dijkstra from the middle expands both sides until the goal pops
    res = dijkstra(g, (0, 5), (0, 9))
    # distances 0,1,1,2,2,3,3, then at 4 the tie (0, 1) vs the goal (0, 9) goes to the smaller cell index
    assert res.expanded == 9 and res.cost == 4.0
    assert dijkstra(g, (0, 5), (0, 1)).expanded == 8  # ... and the other way round the goal wins it


def test_extra_blocked_cells_reroute():
    g = GridGraph(np.zeros((3, 5), dtype=bool), connectivity=4)
    assert astar(g, (1, 0), (1, 4)).cost == 4.0
    detour = astar(g.with_blocked([(1, 2)]), (1, 0), (1, 4))
    assert detour.cost == 6.0 and [1, 2] not in detour.path.tolist()


@pytest.mark.parametrize("search", [dijkstra, astar, bidirectional_astar])
@pytest.mark.parametrize(
    ("start", "goal", "message"),
    [
        ((0, 3), (4, 6), r"start \(0, 3\) is on a blocked cell"),
        ((0, 0), (2, 3), r"goal \(2, 3\) is on a blocked cell"),
        ((-1, 0), (4, 6), r"start \(-1, 0\) is outside the 6 x 7 grid"),
        ((0, 0), (6, 0), r"goal \(6, 0\) is outside the 6 x 7 grid"),
        ((0, 0, 0), (1, 1), r"start must be a \(row, col\) pair"),
        ((0.5, 0), (1, 1), r"start must have integer coordinates"),
    ],
)
def test_bad_cells_raise_a_clear_value_error(search, start, goal, message):
    with pytest.raises(ValueError, match=message):
        search(walled_grid(), start, goal)


def test_bad_options_raise_a_clear_value_error():
    g = walled_grid()
    with pytest.raises(ValueError, match="queue must be one of"):
        dijkstra(g, (0, 0), (1, 1), queue="fibonacci")
    with pytest.raises(ValueError, match="heuristic must be one of"):
        astar(g, (0, 0), (1, 1), heuristic="zero")
    with pytest.raises(ValueError, match=r"a must be in \[0, 1\]"):
        astar(g, (0, 0), (1, 1), a=1.5)
    with pytest.raises(ValueError, match="planner must be one of"):
        plan(g, (0, 0), (1, 1), planner="rrt")
    with pytest.raises(ValueError, match=r"goal \(0, 3\) is on a blocked cell"):
        distance_map(g, (0, 3))
    with pytest.raises(ValueError, match=r"goals must be \(N, 2\)"):
        distance_maps(g, [1, 2, 3])
    with pytest.raises(ValueError, match="dtype must be a floating type"):
        distance_maps(g, [(0, 0)], dtype=np.int32)
    with pytest.raises(TypeError, match="2-D obstacle array"):
        astar(np.zeros(5), (0, 0), (0, 1))


def test_plan_dispatches_and_accepts_a_plain_array():
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[1:4, 2] = True
    expect = dijkstra(blocked, (2, 0), (2, 4)).cost
    for planner, options in [("dijkstra", {"queue": "array"}), ("astar", {"a": 0.2}), ("bidirectional", {})]:
        res = plan(blocked, (2, 0), (2, 4), planner=planner, **options)
        assert res.found and res.cost == pytest.approx(expect)


def test_distance_maps_empty_and_dtype():
    g = walled_grid()
    assert distance_maps(g, np.zeros((0, 2), dtype=int)).shape == (0, 6, 7)
    m = distance_maps(g, [(0, 0), (5, 6)], dtype=np.float64)
    assert m.dtype == np.float64 and m[0, 0, 0] == 0.0 and m[1, 5, 6] == 0.0
    assert np.isinf(m[0][:, 3:]).all() and np.isinf(m[1][:, :4]).all()
