"""ASCII maps: parsing, errors with line and column, round trips."""

import numpy as np
import pytest

from swarm_envs.worlds import World, WorldError, from_ascii, random_world, thesis_world, to_ascii


def test_letters_blocks_and_indentation():
    w = from_ascii("""
        A.#.b
        .@@..
        B...a
    """, name="m")
    assert w.name == "m" and w.shape == (3, 5)
    assert w.obstacles.tolist() == [[False, False, True, False, False],
                                    [False, True, True, False, False],
                                    [False, False, False, False, False]]
    assert w.starts.tolist() == [[0, 0], [2, 0]] and w.goals.tolist() == [[2, 4], [0, 4]]


def test_robot_pairs_instead_of_letters_and_bare_maps():
    w = from_ascii("...\n.@.\n", robots=[((0, 0), (1, 2)), ((1, 0), (0, 2))])
    assert w.starts.tolist() == [[0, 0], [1, 0]] and w.goals.tolist() == [[1, 2], [0, 2]]
    assert from_ascii("..\n@.").n_robots == 0
    assert from_ascii("Aa\r\n..\r\n").shape == (2, 2)  # Windows line ends


@pytest.mark.parametrize("text,message", [
    ("A..\n.@\n", "line 2, column 1: ragged rows: this row has 2 cells, the first row has 3"),
    ("A.a\n.x.\n", "line 2, column 2: goal 'x' has no start 'X'"),
    ("A.a\n.%.\n", "line 2, column 2: unknown character '%'"),
    ("A.a\n\t..\n", "line 2, column 1: unknown character '\\t'"),
    ("A.A\na..\n", "line 1, column 3: letter 'A' appears twice (first at line 1, column 1)"),
    ("A..\n...\n", "line 1, column 1: start 'A' has no goal 'a'"),
    ("..a\n...\n", "line 1, column 3: goal 'a' has no start 'A'"),
    ("B.b\n...\n", "robot letters must be contiguous from 'A': 'A'/'a' is missing but 'B' is used"),
    ("A.a\n\n...\n", "line 2, column 1: empty row inside the map"),
    ("\n\n  \n", "map is empty"),
    # MovingAI's tree 'T' is a robot letter here, not terrain
    ("\nA.a\n.Tb\nB..\n", "line 3, column 2: start 'T' has no goal 't'"),
])
def test_malformed_maps_name_line_and_column(text, message):
    with pytest.raises(WorldError) as err:
        from_ascii(text)
    assert message in str(err.value)


def test_robot_list_errors():
    with pytest.raises(WorldError, match="robots given twice"):
        from_ascii("A.a", robots=[((0, 0), (0, 2))])
    with pytest.raises(WorldError, match=r"robots\[0\] must hold integer cells"):
        from_ascii("...", robots=[((0, 0), (0, 2.0))])
    with pytest.raises(WorldError, match=r"robots\[1\] must be \(\(row, col\), \(row, col\)\)"):
        from_ascii("...", robots=[((0, 0), (0, 2)), (0, 1)])
    with pytest.raises(WorldError, match="robots must be a list"):
        from_ascii("...", robots="AB")
    with pytest.raises(WorldError, match=r"robot 0 goal \(1, 5\) is outside the 2 x 3 grid"):
        from_ascii("...\n...", robots=[((0, 0), (1, 5))])
    with pytest.raises(WorldError, match="non-empty|must be a string"):
        from_ascii(None)


@pytest.mark.parametrize("world", [
    from_ascii("A.b\n.@.\nB.a\n", name="small"),
    thesis_world(10, 20, 7, seed=4),
    random_world(12, 9, 4, 0.3, seed=2),
    World(np.ones((2, 3), dtype=bool), [], []),
])
def test_round_trip(world):
    text = to_ascii(world)
    assert text.endswith("\n") and len(text.splitlines()) == world.rows
    back = from_ascii(text)
    assert back == world
    assert to_ascii(back) == text


def test_to_ascii_refuses_what_it_cannot_write():
    # a robot starting on another robot's goal: one cell, two letters
    w = World(np.zeros((2, 2), dtype=bool), [[0, 0], [0, 1]], [[0, 1], [1, 1]], name="clash")
    with pytest.raises(WorldError, match=r"world 'clash': cell \(0, 1\) holds both 'a' and 'B'"):
        to_ascii(w)
    many = random_world(10, 10, 27, 0.0, seed=0)
    with pytest.raises(WorldError, match="27 robots do not fit the letters A-Z"):
        to_ascii(many)
