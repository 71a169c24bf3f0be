"""Frame rendering time, against a straightforward pygame renderer measured in the same process.

Target (issue 8): ``env.render()`` in "rgb_array" mode of a 256 x 256 world (density 0.3) with 1024
robots in under 50 ms a frame. The frames are real: the env is stepped with random actions (drawn
outside the timed region) so every robot has a trail of ``trail_length`` steps, and each timed draw
gets the positions of a different step. Repeats of the two renderers alternate, so background load
from other processes hits both alike; medians are reported, and the ratio naive / ours.

    python benchmarks/render.py                  # 256 x 256, 1024 robots, automatic cell size (4 px)
    python benchmarks/render.py --cell-size 8    # a 2048 x 2048 frame
    python benchmarks/render.py --side 32 --robots 40 --repeats 50

Columns: ``build`` is the once-per-world cost (static background), paid on the first render after a
reset; ``draw`` is ``FrameRenderer.draw`` alone; ``env.render`` adds stacking the env's trail; the
naive renderer redraws every non-free cell, every trail cell and every robot with ``pygame.draw``
calls each frame (a per-robot Python loop), then copies the pixels out.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import swarm_envs
from swarm_envs.render import FrameRenderer
from swarm_envs.render import frame as look
from swarm_envs.worlds import random_world


class NaiveRenderer:
    """The obvious pygame renderer: nothing cached, one draw call per cell, trail step and robot."""

    def __init__(self, obstacles: np.ndarray, starts: np.ndarray, goals: np.ndarray, cell_size: int,
                 trail_length: int) -> None:
        import pygame

        self.pygame = pygame
        self.obstacles, self.starts, self.goals = obstacles, starts, goals
        self.cs, self.trail_length = cell_size, trail_length
        h, w = obstacles.shape
        self.surface = pygame.Surface((w * cell_size, h * cell_size), 0, 32)
        self.palette = [tuple(int(v) for v in c) for c in look.robot_palette(len(goals))]

    def draw(self, positions: np.ndarray, active: np.ndarray, trail: np.ndarray) -> np.ndarray:
        pg, cs, s = self.pygame, self.cs, self.surface
        s.fill(look.FREE)
        for r, c in np.argwhere(self.obstacles):
            pg.draw.rect(s, look.OBSTACLE, (c * cs, r * cs, cs, cs))
        for r, c in self.starts:
            pg.draw.rect(s, look.START, (c * cs, r * cs, cs, cs))
        for r, c in self.goals:
            pg.draw.rect(s, look.GOAL, (c * cs, r * cs, cs, cs))
        trail = trail[-self.trail_length:]
        newest, oldest = look.TRAIL_CELL_NEWEST, look.TRAIL_CELL_OLDEST
        for k, row in enumerate(trail):
            alpha = oldest + (newest - oldest) * (k + 1) / len(trail)
            for i, (r, c) in enumerate(row):
                if active[i]:
                    robot = self.palette[i]
                    colour = tuple(int(f + (p - f) * alpha) for f, p in zip(look.FREE, robot, strict=True))
                    pg.draw.rect(s, colour, (c * cs, r * cs, cs, cs))
        for i, (r, c) in enumerate(positions):
            if active[i]:
                pg.draw.circle(s, self.palette[i], (c * cs + cs // 2, r * cs + cs // 2), max(cs * 0.45, 1))
        return pg.surfarray.array3d(s).swapaxes(0, 1).copy()


def median_ms(samples: list[float]) -> float:
    return 1000.0 * statistics.median(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=256)
    parser.add_argument("--robots", type=int, default=1024)
    parser.add_argument("--density", type=float, default=0.3)
    parser.add_argument("--cell-size", type=int, default=None, help="pixels per cell (default: automatic)")
    parser.add_argument("--trail-length", type=int, default=12)
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-naive", action="store_true", help="skip the naive baseline")
    args = parser.parse_args()

    world = random_world(args.side, args.side, args.robots, args.density, seed=args.seed)
    env = swarm_envs.parallel_env(world=world, render_mode="rgb_array", max_steps=10**9, connectivity=8,
                                  render_cell_size=args.cell_size, trail_length=args.trail_length)
    env.reset(seed=args.seed)
    rng = np.random.default_rng(args.seed)
    steps = args.trail_length + args.repeats
    actions = rng.integers(0, 9, size=(steps, args.robots))  # drawn before anything is timed
    history = [env.positions]
    snapshots = []  # (positions, present, trail) after each step: what env.render() draws
    for t in range(steps):
        env.step({a: int(actions[t, i]) for i, a in enumerate(env.agents)})
        history.append(env.positions)
        if t >= args.trail_length - 1:
            snapshots.append((env.positions, env.present, np.stack(history[-args.trail_length:])))
    snapshots = snapshots[: args.repeats]

    builds = []
    for _ in range(5):
        t0 = time.perf_counter()
        ours = FrameRenderer(world.obstacles, world.starts, world.goals, args.cell_size, args.trail_length)
        builds.append(time.perf_counter() - t0)
    naive = NaiveRenderer(world.obstacles, world.starts, world.goals, ours.cell_size, args.trail_length)

    draw, naive_draw = [], []
    ours.draw(*snapshots[0])  # warm-up
    for positions, present, trail in snapshots:
        t0 = time.perf_counter()
        ours.draw(positions, present, trail)
        draw.append(time.perf_counter() - t0)
        if not args.no_naive:
            t0 = time.perf_counter()
            naive.draw(positions, present, trail)
            naive_draw.append(time.perf_counter() - t0)

    env.render()  # builds the env's renderer
    env_render = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        frame = env.render()
        env_render.append(time.perf_counter() - t0)

    print(f"world {args.side}x{args.side}, {args.robots} robots, density {args.density}, "
          f"cell {ours.cell_size} px, frame {frame.shape[1]}x{frame.shape[0]}, trail {args.trail_length}, "
          f"{args.repeats} repeats")
    print(f"  build (once per world)  {median_ms(builds):8.2f} ms")
    print(f"  draw                    {median_ms(draw):8.2f} ms   (min {1000 * min(draw):.2f})")
    print(f"  env.render()            {median_ms(env_render):8.2f} ms   target < 50 ms")
    if naive_draw:
        print(f"  naive pygame draw       {median_ms(naive_draw):8.2f} ms   "
              f"ratio naive/ours {statistics.median(naive_draw) / statistics.median(draw):.1f}x")


if __name__ == "__main__":
    main()
