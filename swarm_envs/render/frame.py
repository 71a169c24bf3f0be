"""Offscreen frames of a grid world: an (H * cs, W * cs, 3) uint8 picture per step.

Look (thesis section 2.1): obstacles dark, free cells light, start cells blue, goal cells green. Each
robot has its own colour from a fixed palette and is drawn as a filled circle in its cell, with a
trail of its recent cells blended toward the background (older = paler). A robot standing on its own
goal gets a green ring; the goal of a finished (inactive) robot is filled in solid green. When a cell
is both a start and a goal it is drawn as a goal. Thin grid lines appear from 8 px per cell.

Speed: the static picture (cells, grid lines) is built once. Per frame it is blitted onto an
offscreen ``pygame.Surface`` and trails (and robots on small cells) are painted as whole cell blocks
with numpy fancy indexing into the surface's pixels; on cells of 8 px and more robots are drawn with
``pygame.draw`` / ``pygame.gfxdraw`` circles. The display is never initialised.
"""

from __future__ import annotations

import colorsys

import numpy as np

import pygame
import pygame.gfxdraw

from swarm_envs.render import _sdl

# -- colours (RGB) ---------------------------------------------------------------------------------
FREE = (250, 250, 250)
OBSTACLE = (40, 40, 46)
START = (140, 175, 250)
GOAL = (150, 222, 150)
GOAL_REACHED = (40, 165, 75)
GOAL_RING = (20, 150, 50)
GRID_SHADE = 0.82  # grid lines: the cell colour times this

TRAIL_NEWEST = 0.5  # blend weight of the robot colour in the newest trail cell ...
TRAIL_OLDEST = 0.1  # ... and in a cell trail_length steps old

MAX_FRAME_SIDE = 1024
MIN_CELL, MAX_CELL = 2, 32
GRID_MIN_CELL = 8  # grid lines, and pygame circles instead of pixel masks, from this cell size

ROBOT_RADIUS = 0.36  # of the cell size, circle robots
RING_OUTER = 0.48  # outer radius of the at-goal ring, of the cell size

_GOLDEN = 0.618033988749895


def auto_cell_size(height: int, width: int) -> int:
    """Largest integer in [2, 32] with ``max(height, width) * cs <= 1024`` (2 if even that is too big)."""
    return int(np.clip(MAX_FRAME_SIDE // max(int(height), int(width), 1), MIN_CELL, MAX_CELL))


def robot_palette(n: int) -> np.ndarray:
    """(n, 3) uint8 robot colours, deterministic in ``n``.

    Up to 12 robots: evenly spaced hues. More: golden-ratio hue stepping, cycling through three
    saturation/brightness levels so neighbouring indices differ in more than hue.
    """
    levels = ((0.9, 0.95), (0.7, 0.78), (1.0, 0.62))
    colours = np.empty((n, 3), dtype=np.uint8)
    for i in range(n):
        if n <= 12:
            hue, (sat, val) = i / n, levels[0]
        else:
            hue, (sat, val) = (i * _GOLDEN) % 1.0, levels[i % 3]
        colours[i] = np.round(np.array(colorsys.hsv_to_rgb(hue, sat, val)) * 255)
    return colours


def _disc(cs: int, radius: float) -> np.ndarray:
    """(cs, cs) bool: pixels whose centre lies within ``radius`` of the cell centre."""
    d = np.arange(cs) + 0.5 - cs / 2
    return d[:, None] ** 2 + d[None, :] ** 2 <= radius**2


class FrameRenderer:
    """Draws frames of one world. ``draw`` returns a fresh (H*cs, W*cs, 3) uint8 array each call."""

    def __init__(
        self,
        obstacles: np.ndarray,
        starts: np.ndarray,
        goals: np.ndarray,
        cell_size: int | None = None,
        trail_length: int = 12,
    ) -> None:
        _sdl.use_offscreen_drivers()
        obstacles = np.asarray(obstacles, dtype=bool)
        if obstacles.ndim != 2 or 0 in obstacles.shape:
            raise ValueError(f"obstacles must be a non-empty (H, W) grid, got shape {obstacles.shape}")
        self.height, self.width = obstacles.shape
        self.goals = self._cells(goals, "goals")
        starts = self._cells(starts, "starts")
        self.n_robots = len(self.goals)
        if len(starts) != self.n_robots:
            raise ValueError(f"{len(starts)} starts but {self.n_robots} goals")
        cs = auto_cell_size(self.height, self.width) if cell_size is None else int(cell_size)
        if cs < 1:
            raise ValueError(f"cell_size must be >= 1, got {cell_size}")
        self.cell_size = cs
        self.trail_length = max(int(trail_length), 0)
        self.palette = robot_palette(self.n_robots)

        # The static picture, plain and with every goal drawn as reached.
        cells = np.empty((self.height, self.width, 3), dtype=np.uint8)
        cells[:] = FREE
        cells[obstacles] = OBSTACLE
        cells[starts[:, 0], starts[:, 1]] = START
        self._background = self._upscale(cells, GOAL)
        self._background_reached = self._upscale(cells, GOAL_REACHED)
        self._background_surface = pygame.surfarray.make_surface(self._background.swapaxes(0, 1))
        self._surface = pygame.Surface(self._background_surface.get_size(), 0, 32)

        # Pixel offsets of one cell block, and the robot shapes used on small cells.
        self._dy = np.arange(cs)[None, :, None]
        self._dx = np.arange(cs)[None, None, :]
        # Up to 4 px a robot fills its cell (a cut-off disc reads as a "+"), above that a disc.
        self._robot_mask = np.ones((cs, cs), dtype=bool) if cs <= 4 else _disc(cs, 0.45 * cs)
        inner = _disc(cs, 0.3 * cs)
        if not inner.any():  # 2 px cells: a checkerboard of robot colour and ring green
            inner = (np.arange(cs)[:, None] + np.arange(cs)[None, :]) % 2 == 0
        self._robot_on_goal_mask = inner

    # -- public ------------------------------------------------------------------------------------
    @property
    def frame_shape(self) -> tuple[int, int, int]:
        return (self.height * self.cell_size, self.width * self.cell_size, 3)

    def draw(self, positions: np.ndarray, active: np.ndarray, trail: np.ndarray | None = None) -> np.ndarray:
        """Draw one frame.

        ``positions`` (N, 2) current cells; ``active`` (N,) bool, inactive robots are finished: not
        drawn, no trail, their goal drawn as reached. ``trail`` (K, N, 2) the last K positions oldest
        first (only the newest ``trail_length`` are used; rows of inactive robots are ignored).
        """
        n = self.n_robots
        positions = np.asarray(positions, dtype=np.intp).reshape(n, 2)
        active = np.asarray(active, dtype=bool).reshape(n)
        if trail is None or np.size(trail) == 0 or self.trail_length == 0:
            trail = np.zeros((0, n, 2), dtype=np.intp)
        else:
            trail = np.asarray(trail, dtype=np.intp).reshape(-1, n, 2)[-self.trail_length :]
        robots = np.flatnonzero(active)
        self._check_in_grid(positions[robots], "positions")

        surface = self._surface
        surface.blit(self._background_surface, (0, 0))
        pixels = pygame.surfarray.pixels3d(surface).swapaxes(0, 1)  # (H_px, W_px, 3) view, locks surface
        try:
            done = self.goals[~active]
            rows, cols = self._blocks(done)
            pixels[rows, cols] = self._background_reached[rows, cols]
            self._paint_trails(pixels, positions, robots, trail)
            if self.cell_size < GRID_MIN_CELL:
                self._paint_small_robots(pixels, positions, robots)
        finally:
            del pixels
        if self.cell_size >= GRID_MIN_CELL:
            self._draw_circle_robots(surface, positions, robots)
        return np.array(pygame.surfarray.pixels3d(surface).swapaxes(0, 1), order="C")

    # -- building blocks ---------------------------------------------------------------------------
    def _cells(self, cells: np.ndarray, name: str) -> np.ndarray:
        cells = np.asarray(cells, dtype=np.intp).reshape(-1, 2)
        self._check_in_grid(cells, name)
        return cells

    def _check_in_grid(self, cells: np.ndarray, name: str) -> None:
        bad = (cells[:, 0] < 0) | (cells[:, 0] >= self.height) | (cells[:, 1] < 0) | (cells[:, 1] >= self.width)
        if bad.any():
            raise ValueError(f"{name}: cell {tuple(cells[bad][0])} is outside the {self.height}x{self.width} grid")

    def _upscale(self, cells: np.ndarray, goal_colour: tuple[int, int, int]) -> np.ndarray:
        cells = cells.copy()
        cells[self.goals[:, 0], self.goals[:, 1]] = goal_colour
        cs = self.cell_size
        image = np.repeat(np.repeat(cells, cs, axis=0), cs, axis=1)
        if cs >= GRID_MIN_CELL:
            line = np.zeros(image.shape[:2], dtype=bool)
            line[::cs, :] = line[-1, :] = True
            line[:, ::cs] = line[:, -1] = True
            image[line] = (image[line] * GRID_SHADE).astype(np.uint8)
        return image

    def _blocks(self, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel row/col index arrays, each (M, cs, cs), of the blocks of ``cells`` (M, 2)."""
        cs = self.cell_size
        rows = cells[:, 0, None, None] * cs + self._dy
        cols = cells[:, 1, None, None] * cs + self._dx
        return tuple(np.broadcast_arrays(rows, cols))

    def _paint_trails(self, pixels: np.ndarray, positions: np.ndarray, robots: np.ndarray,
                      trail: np.ndarray) -> None:
        k = len(trail)
        if k == 0 or len(robots) == 0:
            return
        steps = np.repeat(np.arange(k), len(robots))  # oldest step first, robots in index order
        who = np.tile(robots, k)
        cells = trail[steps, who]
        self._check_in_grid(cells, "trail")
        flat = cells[:, 0] * self.width + cells[:, 1]
        # Each cell once: its newest entry, and none under a robot (the robot covers it).
        _, last = np.unique(flat[::-1], return_index=True)
        keep = len(flat) - 1 - last
        occupied = positions[robots, 0] * self.width + positions[robots, 1]
        keep = keep[~np.isin(flat[keep], occupied)]
        if len(keep) == 0:
            return
        age = k - steps[keep]  # 1 = newest
        span = max(self.trail_length - 1, 1)
        alpha = TRAIL_NEWEST - (TRAIL_NEWEST - TRAIL_OLDEST) * (age - 1) / span
        alpha = alpha.astype(np.float32)[:, None, None, None]
        colour = self.palette[who[keep]].astype(np.float32)[:, None, None, :]
        rows, cols = self._blocks(cells[keep])
        under = pixels[rows, cols].astype(np.float32)
        pixels[rows, cols] = (under + (colour - under) * alpha + 0.5).astype(np.uint8)

    def _paint_small_robots(self, pixels: np.ndarray, positions: np.ndarray, robots: np.ndarray) -> None:
        """Robots as pixel masks (cells under 8 px); on its own goal a robot sits in a green square."""
        at_goal = np.all(positions[robots] == self.goals[robots], axis=1)
        on, off = robots[at_goal], robots[~at_goal]
        rows, cols = self._blocks(positions[on])
        pixels[rows, cols] = GOAL_RING
        for group, mask in ((off, self._robot_mask), (on, self._robot_on_goal_mask)):
            rows, cols = self._blocks(positions[group])
            colour = np.broadcast_to(self.palette[group][:, None, None, :], (len(group),) + mask.shape + (3,))
            pixels[rows[:, mask], cols[:, mask]] = colour[:, mask]

    def _draw_circle_robots(self, surface: pygame.Surface, positions: np.ndarray, robots: np.ndarray) -> None:
        """Robots as anti-aliased circles with a darker rim; on its own goal, a green ring around."""
        cs = self.cell_size
        radius = max(int(round(ROBOT_RADIUS * cs)), 1)
        ring_radius = int(round(RING_OUTER * cs))
        ring_width = max(cs // 10, 1)
        half = cs // 2
        for i in robots:
            row, col = positions[i]
            x, y = int(col) * cs + half, int(row) * cs + half
            colour = tuple(int(v) for v in self.palette[i])
            rim = tuple(int(v * 0.55) for v in colour)
            if row == self.goals[i, 0] and col == self.goals[i, 1]:
                pygame.draw.circle(surface, GOAL_RING, (x, y), ring_radius, ring_width)
            pygame.gfxdraw.filled_circle(surface, x, y, radius, colour)
            pygame.gfxdraw.aacircle(surface, x, y, radius, rim)
