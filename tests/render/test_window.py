"""HumanWindow and render_mode="human", as far as a headless machine allows (SDL dummy video driver).

What cannot be checked here: that a window really appears on a screen, is scaled to fit the desktop
and closes on a click of its close button. Under the dummy driver the window exists only in memory,
so these tests check the plumbing: it opens lazily, shows exactly the frame given, treats a QUIT
event as the user closing it, and closes with the env.
"""

from __future__ import annotations

import os

import numpy as np
import pygame
import pytest

import swarm_envs
from swarm_envs.render import HumanWindow
from swarm_envs.worlds import thesis_world

pytestmark = pytest.mark.skipif(os.environ.get("SDL_VIDEODRIVER") != "dummy",
                                reason="needs the SDL dummy video driver (set in tests/conftest.py)")


def gradient(height: int = 40, width: int = 60) -> np.ndarray:
    f = np.zeros((height, width, 3), dtype=np.uint8)
    f[..., 0] = np.arange(width, dtype=np.uint8)[None, :] * 4
    f[..., 1] = np.arange(height, dtype=np.uint8)[:, None] * 6
    f[..., 2] = 77
    return f


def test_window_opens_lazily_shows_the_frame_and_closes():
    window = HumanWindow(title="test")
    assert not window.is_open
    frame = gradient()
    assert window.show(frame) is True
    assert window.is_open and pygame.display.get_caption()[0] == "test"
    screen = pygame.display.get_surface()
    assert screen.get_size() == (60, 40)
    shown = pygame.surfarray.array3d(screen).swapaxes(0, 1)
    assert np.array_equal(shown, frame)
    window.close()
    assert not window.is_open and not pygame.display.get_init()
    window.close()  # closing twice is harmless


def test_window_resizes_for_a_new_frame_size_and_rejects_bad_frames():
    with HumanWindow() as window:
        window.show(gradient(40, 60))
        window.show(gradient(20, 30))
        assert pygame.display.get_surface().get_size() == (30, 20)
        with pytest.raises(ValueError, match=r"frame must be \(H, W, 3\) uint8"):
            window.show(np.zeros((4, 4), np.uint8))
        with pytest.raises(ValueError, match="float32"):
            window.show(np.zeros((4, 4, 3), np.float32))
    assert not window.is_open


def test_quit_event_counts_as_the_user_closing_the_window():
    window = HumanWindow()
    window.show(gradient())
    pygame.event.post(pygame.event.Event(pygame.QUIT))
    assert window.show(gradient()) is False
    assert not window.is_open
    assert window.show(gradient()) is False  # stays closed: no window pops up again


def test_human_render_mode_steps_and_closes_with_the_env():
    env = swarm_envs.parallel_env(world=thesis_world(6, 8, 2, seed=0), render_mode="human", max_steps=5)
    env.metadata = dict(env.metadata, render_fps=1000)  # do not sleep between frames
    env.reset(seed=0)
    assert env.render() is None
    assert pygame.display.get_init() and pygame.display.get_surface().get_size() == (8 * 32, 6 * 32)
    env.step({a: 0 for a in env.agents})
    env.close()
    assert not pygame.display.get_init()


def test_a_frame_larger_than_the_desktop_is_scaled_down_keeping_its_shape():
    with HumanWindow() as window:
        window.show(np.full((3000, 2000, 3), 100, np.uint8))
        desktop = pygame.display.get_desktop_sizes()[0]
        width, height = pygame.display.get_surface().get_size()
        assert height <= 0.9 * desktop[1] + 1 and width <= 0.9 * desktop[0] + 1
        assert width / height == pytest.approx(2000 / 3000, rel=0.01)
