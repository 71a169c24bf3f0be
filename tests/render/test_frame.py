"""FrameRenderer pixels: thesis colours, robot colours, trails, finished robots, errors."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_envs.render import FrameRenderer, auto_cell_size, robot_palette
from swarm_envs.render import frame as look
from swarm_envs.worlds import from_ascii
from tests.render.helpers import cell, centre, corner, is_blue, is_dark, is_green

# Two robots: A (0,0) -> a (0,9), B (2,0) -> b (2,9); obstacles at (0,4) and (1,2).
WORLD = from_ascii(
    """
    A...#....a
    ..#.......
    B........b
    """
)
CELL_SIZES = [2, 4, 5, 6, 8, 16]


def renderer(cs: int | None, trail_length: int = 12, world=WORLD) -> FrameRenderer:
    return FrameRenderer(world.obstacles, world.starts, world.goals, cell_size=cs, trail_length=trail_length)


def away() -> np.ndarray:
    """Robot positions off every start, goal and obstacle."""
    return np.array([[1, 5], [1, 7]])


@pytest.mark.parametrize("cs", CELL_SIZES)
def test_shape_dtype_and_a_fresh_array_each_call(cs):
    r = renderer(cs)
    first = r.draw(away(), np.ones(2, bool))
    assert first.shape == (3 * cs, 10 * cs, 3) == r.frame_shape
    assert first.dtype == np.uint8 and first.flags.c_contiguous and first.flags.writeable
    first[:] = 0  # the caller owns the frame: scribbling on it must not leak into the next one
    second = r.draw(away(), np.ones(2, bool))
    assert second.any() and not np.shares_memory(first, second)


@pytest.mark.parametrize("cs", CELL_SIZES)
def test_thesis_colours_obstacles_dark_starts_blue_goals_green(cs):
    frame = renderer(cs).draw(away(), np.ones(2, bool))
    for row, col in ((0, 4), (1, 2)):
        assert is_dark(centre(frame, cs, row, col)) and is_dark(corner(frame, cs, row, col))
    for row, col in WORLD.starts:
        assert is_blue(centre(frame, cs, row, col)), (row, col)
    for row, col in WORLD.goals:
        assert is_green(corner(frame, cs, row, col)), (row, col)
    free = corner(frame, cs, 1, 0)
    assert min(free) > 200  # free cells light
    assert not (is_blue(free) or is_green(free) or is_dark(free))


def test_goal_cells_carry_their_robots_colour_from_8_px():
    cs = 16
    r = renderer(cs)
    frame = r.draw(away(), np.ones(2, bool))
    for i, (row, col) in enumerate(WORLD.goals):
        assert np.array_equal(centre(frame, cs, row, col), r.palette[i])
        assert is_green(corner(frame, cs, row, col))


def test_palette_is_distinct_deterministic_and_far_from_white():
    for n in (1, 2, 6, 12, 13, 100, 1024, 4096):
        p = robot_palette(n)
        assert p.shape == (n, 3) and p.dtype == np.uint8
        assert len(np.unique(p, axis=0)) == n, n
        assert np.array_equal(p, robot_palette(n))
        assert (p.astype(int).min(axis=1) < 200).all()  # saturated enough to show on near-white cells
        assert (p.max(axis=1) >= 170).all()  # bright enough not to read as an obstacle
    assert robot_palette(0).shape == (0, 3)


@pytest.mark.parametrize("cs", [4, 5, 16])
def test_each_robot_is_drawn_in_its_own_colour(cs):
    rows = "\n".join("." * 14 for _ in range(12))
    robots = [((i, 0), (i, 13)) for i in range(12)]
    world = from_ascii(rows, robots=robots)
    r = renderer(cs, world=world)
    positions = np.array([[i, 3 + i % 5] for i in range(12)])
    frame = r.draw(positions, np.ones(12, bool))
    seen = np.array([centre(frame, cs, row, col) for row, col in positions])
    assert np.array_equal(seen, r.palette.astype(int))
    assert len(np.unique(seen, axis=0)) == 12


def trail_intensity(cs: int, trail_length: int, steps: int) -> tuple[np.ndarray, FrameRenderer]:
    """Per cell of a straight path (0,1)..(0,steps-1): how much the trail changed that cell."""
    world = from_ascii("A" + "." * 14 + "a")
    r = renderer(cs, trail_length=trail_length, world=world)
    trail = np.array([[[0, c]] for c in range(steps)])  # (steps, 1, 2), oldest first, newest = current
    position = trail[-1]
    with_trail = r.draw(position, np.ones(1, bool), trail).astype(int)
    without = r.draw(position, np.ones(1, bool)).astype(int)
    diff = np.abs(with_trail - without).sum(axis=2)
    return np.array([diff[0:cs, c * cs:(c + 1) * cs].sum() for c in range(16)]), r


@pytest.mark.parametrize("cs", [2, 4, 5, 6, 8, 16])
def test_trail_fades_older_positions_less_intense(cs):
    intensity, _ = trail_intensity(cs, trail_length=12, steps=8)
    # Cells 1..6 were left 6..1 steps ago; cell 7 is under the robot; cell 0 is the start.
    # Lines end in the centre of the oldest cell, so only cells 2..6 are fully crossed.
    path = intensity[2:7] if cs >= look.LINE_MIN_CELL else intensity[1:7]
    assert (path > 0).all(), intensity
    assert (np.diff(path) > 0).all(), intensity  # newer = more intense
    assert (intensity[8:] == 0).all()  # nothing ahead of the robot


@pytest.mark.parametrize("cs", [4, 16])
def test_trail_is_cut_at_trail_length(cs):
    intensity, _ = trail_intensity(cs, trail_length=4, steps=10)
    # Positions 6..9 are kept: the trail covers cells 6..8 (lines: from the centre of 6), not 0..5.
    assert (intensity[1:6] == 0).all(), intensity
    assert (intensity[7:9] > 0).all(), intensity
    none, _ = trail_intensity(cs, trail_length=0, steps=10)
    assert (none == 0).all()


def test_trail_skips_waits_and_jumps():
    cs = 16
    world = from_ascii("A" + "." * 14 + "a")
    r = renderer(cs, world=world)
    jump = np.array([[[0, 1]], [[0, 1]], [[0, 9]]])  # a wait, then a teleport of 8 cells (a new episode)
    a = r.draw(jump[-1], np.ones(1, bool), jump)
    b = r.draw(jump[-1], np.ones(1, bool))
    assert np.array_equal(a, b)


@pytest.mark.parametrize("cs", [4, 16])
def test_finished_robots_are_not_drawn_and_their_goal_is_filled(cs):
    r = renderer(cs)
    positions = np.array([WORLD.goals[0], [1, 5]])
    trail = np.stack([np.array([[0, 7], [1, 3]]), np.array([[0, 8], [1, 4]]), positions])
    frame = r.draw(positions, np.array([False, True]), trail)
    goal = cell(frame, cs, *WORLD.goals[0])
    inner = goal[1:-1, 1:-1] if cs >= 8 else goal  # inside the grid lines
    assert (inner == look.GOAL_REACHED).all()
    if cs >= 8:  # grid lines shaded like every other cell's; the goal is in the last column
        line = (np.array(look.GOAL_REACHED) * look.GRID_SHADE).astype(int)
        assert (goal[0] == line).all() and (goal[:, 0] == line).all() and (goal[:, -1] == line).all()
        assert (goal[-1, 1:-1] == look.GOAL_REACHED).all()  # not the last row: no line at the bottom
    bare = r.draw(positions, np.array([False, True]))  # the same without trails
    assert np.array_equal(cell(frame, cs, 0, 7), cell(bare, cs, 0, 7))  # no trail for the finished robot
    assert not np.array_equal(cell(frame, cs, 1, 4), cell(bare, cs, 1, 4))  # the active one has one
    # The other goal is still an open goal.
    assert is_green(corner(frame, cs, *WORLD.goals[1]))
    assert not (cell(frame, cs, *WORLD.goals[1]) == look.GOAL_REACHED).all()


@pytest.mark.parametrize("cs", [2, 4, 5, 16])
def test_robot_on_its_goal_is_marked_green(cs):
    r = renderer(cs)
    positions = np.array([WORLD.goals[0], [1, 5]])
    frame = r.draw(positions, np.ones(2, bool))
    pixels = cell(frame, cs, *WORLD.goals[0]).reshape(-1, 3)
    assert (pixels == r.palette[0]).all(axis=1).any()
    assert (pixels == look.GOAL_RING).all(axis=1).any()  # a ring (a square on small cells) around it
    away_frame = r.draw(away(), np.ones(2, bool))
    assert not (cell(away_frame, cs, *WORLD.goals[0]).reshape(-1, 3) == look.GOAL_RING).all(axis=1).any()


def test_drawing_is_deterministic():
    trail = np.stack([away() - [0, 2], away() - [0, 1], away()])
    one = renderer(16).draw(away(), np.ones(2, bool), trail)
    assert np.array_equal(one, renderer(16).draw(away(), np.ones(2, bool), trail))


def test_auto_cell_size_fits_a_1024_px_frame():
    assert auto_cell_size(10, 20) == 32
    assert auto_cell_size(256, 256) == 4
    assert auto_cell_size(64, 100) == 10
    assert auto_cell_size(600, 600) == 2  # never below 2 px
    assert renderer(None).cell_size == 32


def test_bad_input_names_the_problem():
    r = renderer(4)
    with pytest.raises(ValueError, match=r"positions: cell \(3, 0\) is outside the 3x10 grid"):
        r.draw(np.array([[3, 0], [1, 1]]), np.ones(2, bool))
    with pytest.raises(ValueError, match=r"trail: cell \(0, -1\)"):
        r.draw(away(), np.ones(2, bool), np.array([[[0, -1], [1, 1]]]))
    # A finished robot's position is not drawn, so it is not checked either.
    r.draw(np.array([[-1, -1], [1, 1]]), np.array([False, True]))
    with pytest.raises(ValueError, match="2 starts but 1 goals"):
        FrameRenderer(WORLD.obstacles, WORLD.starts, WORLD.goals[:1])
    with pytest.raises(ValueError, match="obstacles must be a non-empty"):
        FrameRenderer(np.zeros(5, bool), WORLD.starts, WORLD.goals)
    with pytest.raises(ValueError, match="cell_size must be >= 1"):
        FrameRenderer(WORLD.obstacles, WORLD.starts, WORLD.goals, cell_size=0)
    with pytest.raises(ValueError, match=r"goals: cell \(0, 10\)"):
        FrameRenderer(WORLD.obstacles, WORLD.starts, np.array([[0, 10], [2, 9]]))
