"""Offscreen frames of a grid world: an (H * cs, W * cs, 3) uint8 picture per step.

Look (thesis section 2.1): obstacles dark, free cells light, start cells blue, goal cells green. Each
robot has its own colour and is drawn as a filled disc in its cell; from 8 px a cell, its goal carries
a small square of that colour so one can see whose goal it is. The path a robot took over the last
``trail_length`` steps is drawn as a fading trail in its colour (the oldest part palest): a line
through the cell centres on cells of 6 px and more, whole cells blended toward the robot colour below
that. A robot on its own goal gets a green ring (a green square on small cells); a finished robot
(``active`` False, "finish" mode) is not drawn and its goal is filled in solid dark green. A cell that
is both a start and a goal is drawn as a goal. Thin grid lines appear from 8 px a cell.

Speed (a 256 x 256 world with 1024 robots is a 1024 x 1024 frame at 4 px a cell; measured by
``benchmarks/render.py``): what does not change within an episode is built once per renderer, i.e.
once per world. Below 8 px a cell every cell is one flat colour, so a frame is composed at one pixel
per cell (trails and robots included) and SDL scales it up into an offscreen ``pygame.Surface``
(nearest neighbour). From 8 px the full-size static picture (grid lines, goal owner squares) is copied
in instead. Pixel-level work (trail lines, robot masks) is numpy fancy indexing over all robots at
once on a numpy canvas; on cells of 8 px and more robots are anti-aliased ``pygame.gfxdraw`` circles
drawn on the surface. Surfaces are 24-bit with the bytes in R, G, B order, so moving a frame between
surface and numpy is a plain memory copy. The display is never initialised.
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

# Blend weight of the robot colour in the newest and in the oldest part of a trail. Lines are thin, so
# they need more colour than whole-cell trails to be seen.
TRAIL_CELL_NEWEST, TRAIL_CELL_OLDEST = 0.6, 0.12
TRAIL_LINE_NEWEST, TRAIL_LINE_OLDEST = 0.85, 0.15

MAX_FRAME_SIDE = 1024
MIN_CELL, MAX_CELL = 2, 32
GRID_MIN_CELL = 8  # grid lines, goal owner squares and pygame circles from this cell size
LINE_MIN_CELL = 6  # trails as lines through cell centres from this cell size, whole cells below

ROBOT_RADIUS = 0.36  # of the cell size, circle robots
ROBOT_ON_GOAL_RADIUS = 0.3  # smaller, to leave room for the green ring
GOAL_OWNER = 0.25  # side of the robot-coloured square in a goal cell, of the cell size
TRAIL_WIDTH = 0.16  # trail line width, of the cell size (at least 2 px)

_RGB_MASKS = (0x0000FF, 0x00FF00, 0xFF0000, 0)
_PLASTIC = 1.2207440846057596  # root of x**3 = x + 1; steps of the R3 sequence


def auto_cell_size(height: int, width: int) -> int:
    """Largest integer in [2, 32] with ``max(height, width) * cs <= 1024`` (2 if even that is too big)."""
    return int(np.clip(MAX_FRAME_SIDE // max(int(height), int(width), 1), MIN_CELL, MAX_CELL))


def robot_palette(n: int) -> np.ndarray:
    """(n, 3) uint8 robot colours, deterministic in ``n``, pairwise distinct (checked up to 4096).

    Up to 12 robots: evenly spaced saturated hues, as in the thesis figures. More: hue, saturation and
    brightness follow the three-dimensional golden (R3) low-discrepancy sequence, so colours spread over
    the whole space instead of repeating a few hues, and neighbouring indices differ in all three.
    Brightness stays in [0.7, 0.95] and saturation at or above 0.55 so no robot fades into the
    near-white free cells or looks like a dark obstacle.
    """
    i = np.arange(n)
    if n <= 12:
        hsv = np.stack([i / max(n, 1), np.full(n, 0.9), np.full(n, 0.95)], axis=1)
    else:
        step = 1.0 / _PLASTIC ** np.arange(1, 4)
        u = (0.5 + i[:, None] * step[None, :]) % 1.0
        hsv = np.stack([u[:, 0], 0.55 + 0.45 * u[:, 1], 0.7 + 0.25 * u[:, 2]], axis=1)
    rgb = np.array([colorsys.hsv_to_rgb(*row) for row in hsv], dtype=np.float64).reshape(n, 3)
    return np.round(rgb * 255).astype(np.uint8)


def _rgb_surface(width: int, height: int) -> pygame.Surface:
    """A 24-bit surface whose bytes are R, G, B in memory, so a frame is read out with one memcpy.

    (On a big-endian machine the bytes come out B, G, R; ``pixels3d`` still reads them correctly,
    only slower.)
    """
    return pygame.Surface((width, height), 0, 24, _RGB_MASKS)


def _line_stamps(cs: int, pitch: int) -> list[np.ndarray | None]:
    """Per move direction (index (d_row + 1) * 3 + d_col + 1), the pixels of a trail segment.

    Each is a (P,) array of flat pixel offsets (``pitch`` pixels a row) from the top-left corner of
    the start cell: a line ``TRAIL_WIDTH * cs`` pixels wide (at least 2) from the start cell's centre
    to the centre of the neighbour in that direction. Index 4 (no move) is None.
    """
    width = max(int(round(TRAIL_WIDTH * cs)), 2)
    brush = np.arange(width) - (width - 1) // 2
    t = np.linspace(0.0, 1.0, 2 * cs + 1)
    centre = (cs - 1) / 2
    stamps: list[np.ndarray | None] = []
    for d_row in (-1, 0, 1):
        for d_col in (-1, 0, 1):
            if d_row == d_col == 0:
                stamps.append(None)
                continue
            rows = np.rint(centre + t * d_row * cs).astype(np.intp)
            cols = np.rint(centre + t * d_col * cs).astype(np.intp)
            pixels = np.stack(np.broadcast_arrays(rows[:, None, None] + brush[None, :, None],
                                                  cols[:, None, None] + brush[None, None, :]), axis=-1)
            offsets = np.unique(pixels.reshape(-1, 2), axis=0)
            stamps.append(offsets[:, 0] * pitch + offsets[:, 1])
    return stamps


def _disc(cs: int, radius: float) -> np.ndarray:
    """(cs, cs) bool: pixels whose centre lies within ``radius`` of the cell centre."""
    d = np.arange(cs) + 0.5 - cs / 2
    return d[:, None] ** 2 + d[None, :] ** 2 <= radius**2


def _fade(age: np.ndarray, span: int, newest: float, oldest: float) -> np.ndarray:
    """Blend weight of a trail part ``age`` steps old (1 = newest), linear down to ``oldest`` at ``span``."""
    return (newest - (newest - oldest) * (age - 1) / max(span - 1, 1)).astype(np.float32)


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

        # The static picture. Below GRID_MIN_CELL every cell is one flat colour, so frames are composed
        # at one pixel per cell and scaled up by SDL; from GRID_MIN_CELL the full-size picture (grid
        # lines, goal owner squares) is kept, plain and with every goal drawn as reached.
        cells = np.empty((self.height, self.width, 3), dtype=np.uint8)
        cells[:] = FREE
        cells[obstacles] = OBSTACLE
        cells[starts[:, 0], starts[:, 1]] = START
        cells[self.goals[:, 0], self.goals[:, 1]] = GOAL
        self._cell_colours = cells
        self._marker = np.zeros(self.height * self.width, dtype=bool)  # start and goal cells
        self._marker[starts[:, 0] * self.width + starts[:, 1]] = True
        self._marker[self.goals[:, 0] * self.width + self.goals[:, 1]] = True
        self._pitch = self.width * cs  # pixels per frame row
        self._block_offsets = np.arange(cs)[:, None] * self._pitch + np.arange(cs)[None, :]  # of one cell
        self._canvas = np.empty((self.height * cs, self.width * cs, 3), dtype=np.uint8)
        self._per_cell = cs < GRID_MIN_CELL
        self._surface = _rgb_surface(self.width * cs, self.height * cs)
        self._cell_surface = _rgb_surface(self.width, self.height)
        if not self._per_cell:
            self._background = self._picture(cells)
            self._reached_blocks = self._goal_blocks(GOAL_REACHED)

        # Robot shapes used on small cells.
        # Up to 4 px a robot fills its cell (a cut-off disc reads as a "+"), above that a disc.
        self._robot_fills_cell = cs <= 4
        self._robot_mask = np.ones((cs, cs), dtype=bool) if self._robot_fills_cell else _disc(cs, 0.45 * cs)
        inner = _disc(cs, 0.3 * cs)
        if not inner.any():  # 2 px cells: a checkerboard of robot colour and ring green
            inner = (np.arange(cs)[:, None] + np.arange(cs)[None, :]) % 2 == 0
        self._robot_on_goal_mask = inner
        self._line_stamps = _line_stamps(cs, self._pitch) if cs >= LINE_MIN_CELL else None
        self._colour_tuples = ([tuple(c) for c in self.palette.tolist()],
                               [tuple(int(v * 0.55) for v in c) for c in self.palette.tolist()])  # fill, rim
        # Newest-wins buffers for overlapping trails: per pixel for lines, per cell for whole cells.
        # int32 where the priorities fit, because np.maximum.at is about ten times faster on it.
        lines = cs >= LINE_MIN_CELL
        fits = (self.trail_length + 1) * max(self.n_robots, 1) < 2**31
        self._z_dtype = np.int32 if fits else np.int64
        self._zbuffer = np.empty((self.height * cs * self.width * cs) if lines else self.height * self.width,
                                 dtype=self._z_dtype)

    # -- public ------------------------------------------------------------------------------------
    @property
    def frame_shape(self) -> tuple[int, int, int]:
        return (self.height * self.cell_size, self.width * self.cell_size, 3)

    def draw(self, positions: np.ndarray, active: np.ndarray, trail: np.ndarray | None = None) -> np.ndarray:
        """Draw one frame.

        ``positions`` (N, 2) current cells; ``active`` (N,) bool, inactive robots are finished: not
        drawn, no trail, their goal drawn as reached. ``trail`` (K, N, 2) the last K positions oldest
        first, the newest usually equal to ``positions`` (only the newest ``trail_length`` are used;
        rows of inactive robots are ignored).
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
        self._check_in_grid(trail[:, robots].reshape(-1, 2), "trail")
        lines = self.cell_size >= LINE_MIN_CELL

        # Pixel work happens on a numpy canvas, not on the surface's pixels3d view: fancy-index reads
        # through that view are an order of magnitude slower than on an array numpy owns.
        canvas = self._canvas
        if self._per_cell:
            cells = self._cell_colours.copy()
            done = self.goals[~active]
            cells[done[:, 0], done[:, 1]] = GOAL_REACHED
            if not lines:
                self._paint_trail_cells(cells, positions, robots, trail)
            if self._robot_fills_cell:
                at_goal = np.all(positions[robots] == self.goals[robots], axis=1)
                cells[positions[robots, 0], positions[robots, 1]] = np.where(
                    at_goal[:, None], np.array(GOAL_RING, dtype=np.uint8), self.palette[robots])
            self._upscale(cells, canvas)
        else:
            canvas[...] = self._background
            canvas.reshape(-1, 3)[self._blocks(self.goals[~active])] = self._reached_blocks[~active]
        if lines:
            self._paint_trail_lines(canvas, positions, robots, trail)
        if self._per_cell:
            self._paint_small_robots(canvas, positions, robots)
            return canvas.copy()
        self._copy_surface(canvas, to_canvas=False)
        self._draw_circle_robots(self._surface, positions, robots)
        self._copy_surface(canvas, to_canvas=True)
        return canvas.copy()

    def _copy_surface(self, canvas: np.ndarray, to_canvas: bool) -> None:
        """Copy the surface's pixels to the canvas or back (one memcpy: the surface is packed R, G, B)."""
        view = pygame.surfarray.pixels3d(self._surface).swapaxes(0, 1)  # locks the surface while alive
        try:
            if to_canvas:
                canvas[...] = view
            else:
                view[...] = canvas
        finally:
            del view

    # -- building blocks ---------------------------------------------------------------------------
    def _cells(self, cells: np.ndarray, name: str) -> np.ndarray:
        cells = np.asarray(cells, dtype=np.intp).reshape(-1, 2)
        self._check_in_grid(cells, name)
        return cells

    def _check_in_grid(self, cells: np.ndarray, name: str) -> None:
        rows, cols = cells[:, 0], cells[:, 1]
        bad = (rows < 0) | (rows >= self.height) | (cols < 0) | (cols >= self.width)
        if bad.any():
            cell = tuple(int(v) for v in cells[np.flatnonzero(bad)[0]])
            raise ValueError(f"{name}: cell {cell} is outside the {self.height}x{self.width} grid")

    def _upscale(self, cells: np.ndarray, out: np.ndarray) -> None:
        """Write ``cells`` (H, W, 3) into ``out``, each cell a cs x cs block (SDL nearest-neighbour)."""
        pygame.surfarray.blit_array(self._cell_surface, cells.swapaxes(0, 1))
        pygame.transform.scale(self._cell_surface, self._surface.get_size(), self._surface)
        self._copy_surface(out, to_canvas=True)

    def _picture(self, cells: np.ndarray) -> np.ndarray:
        """The full-size static picture from ``cells`` (H, W, 3), with grid lines and goal owner squares."""
        cs = self.cell_size
        shaded = (cells * GRID_SHADE).astype(np.uint8)
        image = np.empty(self.frame_shape, dtype=np.uint8)
        self._upscale(cells, image)
        image[::cs, :] = np.repeat(shaded, cs, axis=1)  # grid lines: each cell's top row and left column ...
        image[:, ::cs] = np.repeat(shaded, cs, axis=0)
        image[-1, :] = np.repeat(shaded[-1], cs, axis=0)  # ... and the far edges of the frame
        image[:, -1] = np.repeat(shaded[:, -1], cs, axis=0)
        if self.n_robots:
            side = max(int(round(GOAL_OWNER * cs)), 2)
            offset = (cs - side) // 2
            d = np.arange(side)
            rows = (self.goals[:, 0] * cs + offset)[:, None, None] + d[None, :, None]
            cols = (self.goals[:, 1] * cs + offset)[:, None, None] + d[None, None, :]
            image[rows, cols] = self.palette[:, None, None, :]
        return image

    def _goal_blocks(self, colour: tuple[int, int, int]) -> np.ndarray:
        """(N, cs, cs, 3): each goal's cell as ``_picture`` draws it, but in ``colour`` and without owner."""
        cs = self.cell_size
        lined = np.zeros((self.n_robots, cs, cs), dtype=bool)
        lined[:, 0, :] = lined[:, :, 0] = True
        lined[self.goals[:, 0] == self.height - 1, -1, :] = True
        lined[self.goals[:, 1] == self.width - 1, :, -1] = True
        flat = np.array(colour, dtype=np.uint8)
        shaded = (flat * GRID_SHADE).astype(np.uint8)
        return np.where(lined[..., None], shaded, flat)

    def _blocks(self, cells: np.ndarray) -> np.ndarray:
        """(M, cs, cs) flat pixel indices (into the frame as (H_px * W_px, 3)) of the blocks of ``cells``."""
        corners = cells[:, 0] * (self.cell_size * self._pitch) + cells[:, 1] * self.cell_size
        return corners[:, None, None] + self._block_offsets[None]

    def _paint_trail_cells(self, cells: np.ndarray, positions: np.ndarray, robots: np.ndarray,
                           trail: np.ndarray) -> None:
        """Small cells, on the (H, W, 3) cell picture: each cell a robot stood on, blended by age.

        Start and goal cells are left as they are: at a few pixels a cell, a tinted marker would no
        longer read as blue or green, and the markers are what one finds one's way by.
        """
        k = len(trail)
        if k == 0 or len(robots) == 0:
            return
        steps = np.repeat(np.arange(k), len(robots))  # oldest step first, robots in index order
        who = np.tile(robots, k)
        visited = trail[steps, who]
        flat = visited[:, 0] * self.width + visited[:, 1]
        # Each cell once: its newest entry (highest index), and none under a robot (the robot covers it).
        order = np.arange(len(flat), dtype=self._z_dtype)
        newest = self._zbuffer
        newest[flat] = -1
        np.maximum.at(newest, flat, order)
        newest[positions[robots, 0] * self.width + positions[robots, 1]] = -1
        keep = np.flatnonzero((newest[flat] == order) & ~self._marker[flat])
        if len(keep) == 0:
            return
        alpha = _fade(k - steps[keep], self.trail_length, TRAIL_CELL_NEWEST, TRAIL_CELL_OLDEST)[:, None]
        colour = self.palette[who[keep]].astype(np.float32)
        rows, cols = visited[keep, 0], visited[keep, 1]
        under = cells[rows, cols].astype(np.float32)
        cells[rows, cols] = (under + (colour - under) * alpha + 0.5).astype(np.uint8)

    def _paint_trail_lines(self, pixels: np.ndarray, positions: np.ndarray, robots: np.ndarray,
                           trail: np.ndarray) -> None:
        """Large cells: one line segment per move, centre to centre, newer segments drawn on top.

        Waits draw nothing, and jumps of more than one cell (not moves) are skipped. Where segments
        overlap, the newest wins through a z-buffer (``np.maximum.at``), so the picture does not depend
        on the order numpy happens to write repeated indices in.
        """
        path = trail[:, robots]
        if len(path) == 0 or not np.array_equal(path[-1], positions[robots]):
            path = np.concatenate([path, positions[robots][None]], axis=0)
        if len(path) < 2 or len(robots) == 0:
            return
        start, end = path[:-1], path[1:]  # (S, M, 2), segment s ends at path row s + 1
        step = np.abs(end - start).max(axis=2)
        seg, who = np.nonzero(step == 1)
        if len(seg) == 0:
            return
        direction = (end[seg, who] - start[seg, who] + 1) @ np.array([3, 1])  # 0..8, 4 would be a wait
        corner = self._blocks(start[seg, who])[:, 0, 0]  # flat pixel index of each start cell's corner
        flats, owners = [], []
        for d in np.unique(direction):
            members = np.flatnonzero(direction == d)
            stamp = self._line_stamps[d]  # flat pixel offsets from the start cell's corner
            flats.append((corner[members, None] + stamp[None, :]).ravel())
            owners.append(np.repeat(members, len(stamp)))
        flat, owner = np.concatenate(flats), np.concatenate(owners)
        # Priority: newer segment first, then lower robot index; unique per segment.
        priority = (seg * self.n_robots + (self.n_robots - 1 - robots[who])).astype(self._z_dtype)
        zbuffer = self._zbuffer
        zbuffer[flat] = -1
        np.maximum.at(zbuffer, flat, priority[owner])
        win = zbuffer[flat] == priority[owner]
        owner = owner[win]
        age = len(start) - seg  # 1 = the move into the current cell
        alpha = _fade(age, self.trail_length, TRAIL_LINE_NEWEST, TRAIL_LINE_OLDEST)[owner, None]
        colour = self.palette[robots[who]].astype(np.float32)[owner]
        flat = flat[win]
        out = pixels.reshape(-1, 3)
        under = out[flat].astype(np.float32)
        out[flat] = (under + (colour - under) * alpha + 0.5).astype(np.uint8)

    def _paint_small_robots(self, pixels: np.ndarray, positions: np.ndarray, robots: np.ndarray) -> None:
        """Robots as pixel masks (cells under 8 px); on its own goal a robot sits in a green square.

        Where a robot fills its cell, the cell picture already holds it (and the green square of a
        robot on its goal); only the robot colour inside that square is left to paint.
        """
        at_goal = np.all(positions[robots] == self.goals[robots], axis=1)
        on, off = robots[at_goal], robots[~at_goal]
        out = pixels.reshape(-1, 3)
        if self._robot_fills_cell:
            groups = ((on, self._robot_on_goal_mask),)
        else:
            out[self._blocks(positions[on])] = GOAL_RING
            groups = ((off, self._robot_mask), (on, self._robot_on_goal_mask))
        for group, mask in groups:
            index = self._blocks(positions[group])[:, mask]  # (M, pixels in the mask)
            out[index] = self.palette[group][:, None, :]

    def _draw_circle_robots(self, surface: pygame.Surface, positions: np.ndarray, robots: np.ndarray) -> None:
        """Robots as anti-aliased circles with a darker rim; on its own goal a smaller disc in a green ring.

        A per-robot loop, but each robot is two or three C calls: about 4 ms for 1024 robots, and cells
        of 8 px and more only occur on grids up to 128 cells a side at the automatic cell size.
        """
        cs = self.cell_size
        radius = max(int(round(ROBOT_RADIUS * cs)), 1)
        docked = max(int(round(ROBOT_ON_GOAL_RADIUS * cs)), 1)
        ring_radius = max(cs // 2 - 1, 1)  # inside the grid lines
        ring_width = max(cs // 8, 1)
        centres = positions[robots, ::-1] * cs + cs // 2  # (x, y) pixels
        at_goal = np.all(positions[robots] == self.goals[robots], axis=1)
        colours, rims = self._colour_tuples
        ring, filled, outline = pygame.draw.circle, pygame.gfxdraw.filled_circle, pygame.gfxdraw.aacircle
        for i, (x, y), on_goal in zip(robots.tolist(), centres.tolist(), at_goal.tolist(), strict=True):
            r = radius
            if on_goal:
                ring(surface, GOAL_RING, (x, y), ring_radius, ring_width)
                r = docked
            filled(surface, x, y, r, colours[i])
            outline(surface, x, y, r, rims[i])
