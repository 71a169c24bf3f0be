"""env.render() in "rgb_array" mode: frame sizes, what the frame shows, and SDL driver handling."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pygame
import pytest

import swarm_envs
from swarm_envs.render import FrameRenderer, _sdl, robot_palette
from swarm_envs.render import frame as look
from swarm_envs.worlds import WorldSpec, from_ascii, named, thesis_world
from tests.render.helpers import centre, corner, is_blue, is_dark, is_green

CORRIDOR = from_ascii(
    """
    ##########
    A........a
    ##########
    """
)


@pytest.mark.parametrize(
    "world, cell_size, shape",
    [
        (thesis_world(10, 20, 4, seed=1), None, (320, 640, 3)),  # automatic: 32 px cells
        (thesis_world(10, 20, 4, seed=1), 3, (30, 60, 3)),
        (WorldSpec("random", {"rows": 16, "cols": 12, "n_robots": 8, "density": 0.2}), 5, (80, 60, 3)),
        (named("corridor-head-on"), 8, None),
        (CORRIDOR, 13, (39, 130, 3)),
    ],
    ids=["thesis-auto", "thesis-3px", "random-spec-5px", "catalog-8px", "ascii-13px"],
)
def test_frame_shape_and_dtype(world, cell_size, shape):
    env = swarm_envs.parallel_env(world=world, render_mode="rgb_array", render_cell_size=cell_size,
                                  max_steps=10)
    env.reset(seed=2)
    frame = env.render()
    h, w = env.grid_shape
    assert frame.dtype == np.uint8 and frame.shape == (shape or (h * 8, w * 8, 3))
    env.step({a: env.action_space(a).sample() for a in env.agents})
    assert env.render().shape == frame.shape


@pytest.mark.parametrize("cs", [4, 16])
def test_frame_shows_the_world_and_the_robots_path(cs):
    world = from_ascii(
        """
        A...#...a
        .........
        B.......b
        """
    )
    env = swarm_envs.parallel_env(world=world, render_mode="rgb_array", render_cell_size=cs, max_steps=20)
    env.reset(seed=0)
    east = 3
    for _ in range(3):
        env.step({a: east for a in env.agents})
    frame = env.render()
    assert (env.positions == [[0, 3], [2, 3]]).all()
    assert is_dark(centre(frame, cs, 0, 4))
    assert is_blue(corner(frame, cs, 0, 0)) and is_blue(corner(frame, cs, 2, 0))  # starts, left behind
    assert is_green(corner(frame, cs, 0, 8)) and is_green(corner(frame, cs, 2, 8))
    palette = robot_palette(2)
    assert np.array_equal(centre(frame, cs, 0, 3), palette[0])
    assert np.array_equal(centre(frame, cs, 2, 3), palette[1])
    # The trail: cells (row, 1) and (row, 2) tinted toward the robot, (row, 2) more strongly.
    free = np.array(look.FREE)
    for row, colour in ((0, palette[0]), (2, palette[1])):
        older, newer = (centre(frame, cs, row, c) for c in (1, 2))
        towards = (colour.astype(int) - free)
        assert 0 < (older - free) @ towards < (newer - free) @ towards


def test_finish_mode_hides_arrived_robots():
    env = swarm_envs.parallel_env(world=CORRIDOR, render_mode="rgb_array", render_cell_size=4,
                                  on_goal="finish", max_steps=20)
    env.reset(seed=0)
    for _ in range(9):
        env.step({a: 3 for a in env.agents})
    assert not env.present.any()
    frame = env.render()
    assert (frame[4:8, 36:40] == look.GOAL_REACHED).all()  # the goal, filled in
    assert not (frame == robot_palette(1)[0]).all(axis=2).any()  # the robot is nowhere


def test_render_errors():
    env = swarm_envs.parallel_env(world=CORRIDOR, render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="reset"):
        env.render()
    quiet = swarm_envs.parallel_env(world=CORRIDOR)
    quiet.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert quiet.render() is None


RENDER_SCRIPT = textwrap.dedent(
    """
    import os
    import swarm_envs
    from swarm_envs.worlds import thesis_world
    env = swarm_envs.parallel_env(world=thesis_world(6, 8, 2, seed=0), render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    import pygame
    print(frame.shape, frame.dtype, int(frame.sum()) > 0, os.environ.get("SDL_VIDEODRIVER"),
          pygame.display.get_init())
    """
)


def test_rgb_array_works_in_a_fresh_headless_process():
    """Nothing set by the user, no display: the library must select what SDL needs by itself."""
    env = {k: v for k, v in os.environ.items() if k not in ("SDL_VIDEODRIVER", "DISPLAY", "WAYLAND_DISPLAY")}
    out = subprocess.run([sys.executable, "-c", RENDER_SCRIPT], env=env, capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.strip() == "(192, 256, 3) uint8 True dummy False", out.stdout + out.stderr


def test_driver_switches_keep_the_users_choice(monkeypatch):
    if pygame.display.get_init():
        pytest.skip("a display is initialised in this process; the switches rightly do nothing then")
    monkeypatch.setattr(_sdl, "_set_by_us", set())
    for name in ("SDL_VIDEODRIVER", "SDL_AUDIODRIVER", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)
    _sdl.use_offscreen_drivers()  # headless, nothing chosen: dummy drivers ...
    assert os.environ["SDL_VIDEODRIVER"] == os.environ["SDL_AUDIODRIVER"] == "dummy"
    _sdl.use_window_drivers()  # ... taken back before a real window opens
    assert "SDL_VIDEODRIVER" not in os.environ and "SDL_AUDIODRIVER" not in os.environ

    monkeypatch.setenv("SDL_VIDEODRIVER", "offscreen")  # the user's choice is never touched
    _sdl.use_offscreen_drivers()
    _sdl.use_window_drivers()
    assert os.environ["SDL_VIDEODRIVER"] == "offscreen"

    monkeypatch.delenv("SDL_VIDEODRIVER")
    monkeypatch.delenv("SDL_AUDIODRIVER", raising=False)
    monkeypatch.setenv("DISPLAY", ":99")  # a display: nothing is set, the user's own windows stay real
    _sdl.use_offscreen_drivers()
    assert "SDL_VIDEODRIVER" not in os.environ
    frame = FrameRenderer(CORRIDOR.obstacles, CORRIDOR.starts, CORRIDOR.goals, cell_size=4).draw(
        CORRIDOR.starts, np.ones(1, bool))
    assert frame.shape == (12, 40, 3) and not pygame.display.get_init()  # frames need no display
