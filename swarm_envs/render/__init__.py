"""Rendering: offscreen frames (``FrameRenderer``) and a pygame window for "human" mode (``HumanWindow``)."""

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # before anything below imports pygame

from swarm_envs.render.frame import FrameRenderer, auto_cell_size, robot_palette  # noqa: E402
from swarm_envs.render.window import HumanWindow  # noqa: E402

__all__ = ["FrameRenderer", "HumanWindow", "auto_cell_size", "robot_palette"]
