"""The movement rule on hand-built situations, and the vectorized step against the reference."""

import numpy as np
import pytest

from swarm_envs import actions
from swarm_envs.core.dynamics import resolve_moves, static_valid
from swarm_envs.planning import GridGraph
from tests.env.reference import check_joint_step, reference_moves

A = {name: i for i, name in enumerate(actions.NAMES_8)}


def joint_step(obstacles, positions, acts, corner_cutting=False, present=None):
    positions = np.asarray(positions, dtype=np.int64)
    acts = np.asarray([A[a] if isinstance(a, str) else a for a in acts], dtype=np.int64)
    n = len(positions)
    present = np.ones(n, dtype=bool) if present is None else np.asarray(present)
    grid = GridGraph(obstacles, 8, corner_cutting)
    occ = np.full(obstacles.shape, -1, dtype=np.int64)
    occ[positions[present, 0], positions[present, 1]] = np.flatnonzero(present)
    valid = static_valid(positions, acts, grid.move_masks()) & present
    moved = resolve_moves(positions, positions + actions.DELTAS_8[acts], valid, present, occ)
    return moved


def free(h, w):
    return np.zeros((h, w), dtype=bool)


def test_single_move_and_wait():
    assert joint_step(free(3, 3), [(1, 1)], ["E"]).tolist() == [True]
    assert joint_step(free(3, 3), [(1, 1)], ["wait"]).tolist() == [False]


def test_static_refusals():
    obs = free(3, 3)
    obs[0, 1] = True
    assert joint_step(obs, [(1, 1)], ["N"]).tolist() == [False]  # obstacle
    assert joint_step(obs, [(0, 0)], ["W"]).tolist() == [False]  # off the grid
    assert joint_step(obs, [(1, 0)], ["NE"]).tolist() == [False]  # into the obstacle
    assert joint_step(obs, [(1, 2)], ["NW"]).tolist() == [False]  # into the obstacle diagonally
    assert joint_step(obs, [(0, 0)], ["SE"]).tolist() == [False]  # cuts the corner of (0, 1)
    assert joint_step(obs, [(0, 0)], ["SE"], corner_cutting=True).tolist() == [True]


def test_vertex_conflict_refuses_every_mover():
    moved = joint_step(free(3, 3), [(1, 0), (1, 2)], ["E", "W"])
    assert moved.tolist() == [False, False]


def test_moving_into_a_resting_robot_is_refused():
    assert joint_step(free(3, 3), [(1, 0), (1, 1)], ["E", "wait"]).tolist() == [False, False]


def test_swap_refused_follow_allowed():
    assert joint_step(free(1, 3), [(0, 0), (0, 1)], ["E", "W"]).tolist() == [False, False]
    assert joint_step(free(1, 3), [(0, 0), (0, 1)], ["E", "E"]).tolist() == [True, True]


def test_crossing_diagonals_refused():
    assert joint_step(free(2, 2), [(0, 0), (0, 1)], ["SE", "SW"]).tolist() == [False, False]
    assert joint_step(free(2, 2), [(0, 0), (1, 1)], ["SE", "NW"]).tolist() == [False, False]  # swap
    # parallel diagonals through different blocks are fine
    assert joint_step(free(3, 3), [(0, 0), (0, 1)], ["SE", "SE"]).tolist() == [True, True]


def test_rotation_of_three_goes_through():
    # (0,0) -> (0,1) -> (1,1) -> (0,0)? the last is a diagonal: use a 2x2 ring of 4, not a 3-cycle
    moved = joint_step(free(2, 2), [(0, 0), (0, 1), (1, 1), (1, 0)], ["E", "S", "W", "N"])
    assert moved.tolist() == [True, True, True, True]


def test_refusal_cascades_along_a_chain_of_followers():
    # robots in a row all move east, the head runs into a wall: everyone stays
    moved = joint_step(free(1, 5), [(0, 4), (0, 3), (0, 2), (0, 1), (0, 0)], ["E"] * 5)
    assert moved.tolist() == [False] * 5
    # a head that can move lets the chain follow
    moved = joint_step(free(1, 6), [(0, 4), (0, 3), (0, 2), (0, 1), (0, 0)], ["E"] * 5)
    assert moved.tolist() == [True] * 5


def test_absent_robots_do_not_block():
    moved = joint_step(free(1, 3), [(0, 0), (0, 1)], ["E", "wait"], present=[True, False])
    assert moved.tolist() == [True, False]


@pytest.mark.parametrize("corner_cutting", [False, True])
def test_vectorized_step_matches_reference_on_crowded_grids(corner_cutting):
    rng = np.random.default_rng(7)
    for _ in range(300):
        h, w = rng.integers(2, 7, size=2)
        obstacles = rng.random((h, w)) < 0.2
        free_cells = np.argwhere(~obstacles)
        if len(free_cells) < 2:
            continue
        n = int(rng.integers(1, min(len(free_cells), 12) + 1))
        positions = free_cells[rng.choice(len(free_cells), n, replace=False)]
        present = rng.random(n) < 0.9
        acts = rng.integers(0, 9, size=n)
        moved = joint_step(obstacles, positions, acts, corner_cutting, present)
        ref_target, ref_moving = reference_moves(obstacles, positions, present, acts, actions.DELTAS_8,
                                                 corner_cutting)
        assert moved.tolist() == ref_moving
        after = positions + np.where(moved[:, None], actions.DELTAS_8[acts], 0)
        assert [tuple(p) for p in after] == [tuple(t) for t in ref_target]
        assert check_joint_step(obstacles, positions, after, present) == []
