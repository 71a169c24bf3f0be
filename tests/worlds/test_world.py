"""World: validation messages, value semantics, reachability."""

import copy
import pickle
import re

import numpy as np
import pytest

from swarm_envs.worlds import World, WorldError, from_ascii


def open_grid(rows=3, cols=4, blocked=()):
    grid = np.zeros((rows, cols), dtype=bool)
    for r, c in blocked:
        grid[r, c] = True
    return grid


def test_valid_world_exposes_its_content():
    w = World(open_grid(blocked=[(1, 1)]), [[0, 0], [2, 3]], [[0, 3], [2, 0]], name="w")
    assert w.shape == (3, 4) and w.rows == 3 and w.cols == 4
    assert w.n_robots == 2 and w.n_obstacles == 1
    assert w.starts.dtype == np.int64 and w.goals.shape == (2, 2)
    assert "n_robots=2" in repr(w)


@pytest.mark.parametrize("kind,cells,expected", [
    ("start", [[0, 4]], "robot 0 start (0, 4) is outside the 3 x 4 grid"),
    ("start", [[-1, 0]], "robot 0 start (-1, 0) is outside the 3 x 4 grid"),
    ("goal", [[3, 0]], "robot 0 goal (3, 0) is outside the 3 x 4 grid"),
])
def test_robot_outside_grid_names_robot_and_cell(kind, cells, expected):
    other = [[2, 2]]
    starts, goals = (cells, other) if kind == "start" else (other, cells)
    with pytest.raises(WorldError, match="^" + re.escape("world 'w': " + expected)) as err:
        World(open_grid(), starts, goals, name="w")
    assert err.value.robot == 0 and err.value.kind == kind


def test_robot_on_obstacle_names_robot_and_cell():
    grid = open_grid(blocked=[(1, 2)])
    with pytest.raises(WorldError, match=r"robot 1 goal \(1, 2\) is on an obstacle") as err:
        World(grid, [[0, 0], [0, 1]], [[2, 2], [1, 2]])
    assert (err.value.robot, err.value.kind) == (1, "goal")
    with pytest.raises(WorldError, match=r"^world: robot 0 start \(1, 2\) is on an obstacle"):
        World(grid, [[1, 2]], [[0, 0]])


def test_shared_start_and_shared_goal_name_both_robots():
    with pytest.raises(WorldError, match=r"robots 0 and 2 share the start cell \(0, 0\)"):
        World(open_grid(), [[0, 0], [1, 0], [0, 0]], [[0, 3], [1, 3], [2, 3]])
    with pytest.raises(WorldError, match=r"robots 1 and 2 share the goal cell \(2, 3\)"):
        World(open_grid(), [[0, 0], [1, 0], [2, 0]], [[0, 3], [2, 3], [2, 3]])


def test_a_robot_may_start_on_another_robots_goal():
    w = World(open_grid(), [[0, 0], [0, 1]], [[0, 1], [0, 2]])
    assert w.n_robots == 2


def test_too_many_robots_is_reported_as_such():
    grid = open_grid(1, 3, blocked=[(0, 1)])  # two free cells
    with pytest.raises(WorldError, match="3 robots but only 2 free cells"):
        World(grid, [[0, 0], [0, 2], [0, 0]], [[0, 2], [0, 0], [0, 2]])


def test_mismatched_and_malformed_cells():
    with pytest.raises(WorldError, match="2 starts but 1 goals"):
        World(open_grid(), [[0, 0], [0, 1]], [[0, 3]])
    with pytest.raises(WorldError, match=r"starts must be an \(N, 2\) array"):
        World(open_grid(), [[0, 0, 0]], [[0, 3]])
    with pytest.raises(WorldError, match="goals must hold integer cells"):
        World(open_grid(), [[0, 0]], [[0.5, 3]])
    with pytest.raises(WorldError, match="starts must hold integer cells"):
        World(open_grid(), [[np.nan, 0]], [[0, 3]])
    # integral floats are cells
    assert World(open_grid(), [[0.0, 0.0]], [[0, 3]]).starts.tolist() == [[0, 0]]


def test_obstacles_must_be_a_boolean_grid():
    with pytest.raises(WorldError, match="non-empty 2-D grid"):
        World(np.zeros(4, dtype=bool), [[0, 0]], [[0, 1]])
    with pytest.raises(WorldError, match="non-empty 2-D grid"):
        World(np.zeros((0, 3), dtype=bool), [], [])
    with pytest.raises(WorldError, match="booleans or 0/1"):
        World(np.array([[0, 2], [0, 0]]), [[0, 0]], [[1, 1]])
    with pytest.raises(WorldError, match="booleans or 0/1"):
        World(np.array([["a", "b"]]), [[0, 0]], [[0, 1]])
    assert World(np.array([[0, 1], [0, 0]]), [[0, 0]], [[1, 1]]).n_obstacles == 1


def test_world_is_immutable_and_copies_its_input():
    grid = open_grid()
    starts = np.array([[0, 0]])
    w = World(grid, starts, [[2, 3]])
    grid[0, 1] = True
    starts[0, 0] = 2
    assert w.n_obstacles == 0 and w.starts.tolist() == [[0, 0]]
    with pytest.raises(ValueError):
        w.obstacles[0, 0] = True
    with pytest.raises(ValueError):
        w.goals[0, 0] = 1
    with pytest.raises(AttributeError):
        w.name = "other"


def test_equality_and_hash_by_content_not_name():
    a = World(open_grid(blocked=[(1, 1)]), [[0, 0]], [[2, 3]], name="a")
    b = World(open_grid(blocked=[(1, 1)]), np.array([[0, 0]], dtype=np.int32), [[2, 3]], name="b")
    assert a == b and hash(a) == hash(b) and a.digest == b.digest
    assert len({a, b}) == 1
    assert a != World(open_grid(blocked=[(1, 2)]), [[0, 0]], [[2, 3]])
    assert a != World(open_grid(blocked=[(1, 1)]), [[0, 1]], [[2, 3]])
    assert a != World(open_grid(blocked=[(1, 1)]), [[0, 0]], [[2, 2]])
    # same cells flattened differently: a 2 x 6 grid is not a 3 x 4 grid
    assert World(open_grid(2, 6), [[0, 0]], [[1, 1]]) != World(open_grid(3, 4), [[0, 0]], [[1, 1]])
    # robot order is part of the content (robot i has goal i)
    two = World(open_grid(), [[0, 0], [1, 0]], [[0, 3], [1, 3]])
    assert two != World(open_grid(), [[1, 0], [0, 0]], [[1, 3], [0, 3]])
    assert a != "a" and a.with_name("c") == a and a.with_name("c").name == "c"


def test_pickle_and_deepcopy_keep_value_and_read_only_arrays():
    w = from_ascii("A.@\n..a\n", name="p")
    for clone in (pickle.loads(pickle.dumps(w)), copy.deepcopy(w)):
        assert clone == w and clone.name == "p" and hash(clone) == hash(w)
        assert not clone.obstacles.flags.writeable and not clone.starts.flags.writeable


def test_reachability_checks_name_the_robot():
    w = from_ascii("""
        A.@.b
        ..@..
        B.@.a
    """, name="split")
    assert w.unreachable_robots() == [0, 1]
    expected = ("world 'split': robot 0 cannot reach its goal (2, 4) from its start (0, 0) (4-connected); "
                "1 more robot is cut off too")
    with pytest.raises(WorldError, match=re.escape(expected)) as err:
        w.check_reachable()
    assert err.value.robot == 0


def test_diagonal_gap_is_passable_only_with_corner_cutting():
    w = from_ascii("""
        A@
        @a
    """)
    assert w.unreachable_robots(8, corner_cutting=True) == []
    assert w.unreachable_robots(8, corner_cutting=False) == [0]
    assert w.unreachable_robots(4) == [0]
    with pytest.raises(WorldError, match=r"\(8-connected\)"):
        w.check_reachable(8)
    w.check_reachable(8, corner_cutting=True)
