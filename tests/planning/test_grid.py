"""GridGraph and connected_components against the written-out move rule of ``reference.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components as sp_components

from swarm_envs import actions
from swarm_envs.planning import GridGraph, connected_components
from tests.planning import reference as ref

GRIDS = [(seed, conn, cc) for seed in range(6) for conn in (4, 8) for cc in (False, True)]


def random_grid(seed, shape=(9, 12), density=0.3):
    return ref.random_blocked(np.random.default_rng(seed), *shape, density)


@pytest.mark.parametrize(("seed", "conn", "cc"), GRIDS)
def test_move_masks_neighbors_and_move_allowed_agree_with_the_rule(seed, conn, cc):
    blocked = random_grid(seed)
    g = GridGraph(blocked, conn, cc)
    masks = g.move_masks()
    assert masks.shape == (*blocked.shape, len(actions.deltas(conn)) - 1) and not masks.flags.writeable
    assert g.move_masks() is masks  # computed once
    for r in range(blocked.shape[0]):
        for c in range(blocked.shape[1]):
            for k, (dr, dc) in enumerate(actions.deltas(conn)[1:]):
                expect = ref.step_ok(blocked, (r, c), (r + dr, c + dc), conn, cc)
                assert masks[r, c, k] == expect == g.move_allowed((r, c), (dr, dc)), ((r, c), (dr, dc))
            expect_n = [((r + dr, c + dc), math.hypot(dr, dc)) for (dr, dc) in actions.deltas(conn)[1:]
                        if ref.step_ok(blocked, (r, c), (r + dr, c + dc), conn, cc)]
            assert g.neighbors((r, c)) == expect_n


def test_move_allowed_rejects_non_moves():
    g4 = GridGraph(np.zeros((3, 3), dtype=bool), connectivity=4)
    g8 = GridGraph(np.zeros((3, 3), dtype=bool), connectivity=8)
    assert not g4.move_allowed((1, 1), (1, 1)) and g8.move_allowed((1, 1), (1, 1))
    for g in (g4, g8):
        assert not g.move_allowed((1, 1), (0, 0))  # waiting is not an edge
        assert not g.move_allowed((0, 0), (2, 0))  # neither is a jump
        assert not g.move_allowed((0, 0), (-1, 0))  # nor leaving the grid
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[1, 1] = True
    assert not GridGraph(blocked).move_allowed((1, 1), (0, 1))  # nor moving off an obstacle


def test_graph_keeps_a_private_frozen_copy():
    blocked = np.zeros((3, 4), dtype=bool)
    g = GridGraph(blocked)
    assert blocked.flags.writeable  # the caller's array is not frozen in place
    blocked[0, 0] = True
    assert not g.blocked[0, 0] and not g.blocked.flags.writeable


def test_with_blocked_from_world_and_validation():
    g = GridGraph(np.zeros((3, 4), dtype=bool), connectivity=4, corner_cutting=True)
    h = g.with_blocked([(0, 1), (2, 3), (9, 9), (-1, 0)])  # off-grid cells are ignored
    assert h.blocked.sum() == 2 and h.blocked[0, 1] and h.blocked[2, 3] and not g.blocked.any()
    assert (h.connectivity, h.corner_cutting) == (4, True)
    assert g.with_blocked(np.zeros((0, 2), dtype=int)).blocked.sum() == 0

    class FakeWorld:
        obstacles = np.eye(3, dtype=bool)

    w = GridGraph.from_world(FakeWorld(), connectivity=4)
    assert w.connectivity == 4 and np.array_equal(w.blocked, np.eye(3, dtype=bool))
    with pytest.raises(ValueError, match="connectivity must be 4 or 8"):
        GridGraph(np.zeros((2, 2)), connectivity=6)
    with pytest.raises(ValueError, match="non-empty 2-D"):
        GridGraph(np.zeros(4))


def test_path_cost_accepts_edges_and_names_bad_steps():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = True
    g = GridGraph(blocked)
    assert g.path_cost([(1, 0), (1, 1), (2, 2)]) == pytest.approx(1 + math.sqrt(2))
    assert g.path_cost([(1, 0)]) == 0.0
    with pytest.raises(ValueError, match="not neighbours"):
        g.path_cost([(1, 0), (1, 2)])
    with pytest.raises(ValueError, match="cuts a corner"):
        g.path_cost([(0, 0), (1, 1)])  # (0,1) is blocked
    with pytest.raises(ValueError, match="diagonal step"):
        GridGraph(np.zeros((2, 2), dtype=bool), connectivity=4).path_cost([(0, 0), (1, 1)])


@pytest.mark.parametrize(("seed", "conn", "cc"), GRIDS)
def test_connected_components_match_scipy(seed, conn, cc):
    blocked = random_grid(seed, (15, 17), 0.4)
    labels = connected_components(blocked, conn, cc)
    assert (labels[blocked] == -1).all() and (labels[~blocked] >= 0).all()
    _, sp = sp_components(ref.scipy_graph(blocked, conn, cc), directed=False)
    sp = sp.reshape(blocked.shape)
    free = ~blocked
    # same partition: the label pairs correspond one to one
    pairs = set(zip(labels[free].tolist(), sp[free].tolist(), strict=True))
    assert len(pairs) == len(set(labels[free].tolist())) == len(set(sp[free].tolist()))
