"""Write the group worlds of thesis chapter 6 (``group-6-1.yaml`` .. ``group-6-4.yaml``).

Run from anywhere: ``python configs/worlds/_make_group_worlds.py``. The output is committed;
this script documents how it was made and makes it bit-for-bit reproducible (fixed seeds,
one ``numpy.random.default_rng`` stream per world). ``--check`` compares instead of writing.

The thesis gives only R, C, N and the obstacle count of worlds 6.1-6.4 (section 6.1) and
says that the robots start and finish as a group, that the obstacles of all but one world
were generated "using predefined rules", and that world 6.3 is world 6.2 with fewer robots.
The rules used here:

* Formation: robot ``i`` sits at cell ``i`` (column-major) of a compact block of ``rows_b``
  rows, at the left edge (columns 1..) for the starts and at the right edge for the goals,
  both centred vertically, so the goal formation is the start formation translated and
  every robot keeps its place in the group.
* Generated obstacles (6.1, 6.2): every free cell outside the two formation zones (each
  block plus a one-cell margin, kept free so the group can form) is visited once in a seeded
  random order and blocked unless that would split the free space; this stops at exactly the
  caption's count of distinct obstacle cells. So every free cell stays reachable from every
  other one (4-connected, hence also 8-connected without corner cutting): solvable by
  construction, and the group can move as one. At 6.1's density (500 of 1000 cells) the
  result is maze-like, which matches the roughly doubled path lengths of Table 6.1
  (about 100 iterations for 50 columns); 6.2's 25 % leaves near-straight paths (Table 6.2:
  about 160 iterations for 160 columns).
* World 6.3 is world 6.2's grid with the first 7 robots of its formation (Fig. 6.3).
* World 6.4 is the hand-made one: 81 obstacles forming a U-shaped pocket that opens towards
  the group on its straight line to the goal (the robots must back out or go around, as A*
  did in Fig. 6.4b) and staggered walls that make the route weave.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from swarm_envs.planning.components import connected_components
from swarm_envs.worlds import World, to_ascii

HERE = Path(__file__).resolve().parent


def formation(n: int, rows_b: int, top: int, left: int) -> np.ndarray:
    """``(n, 2)`` cells of a column-major block of ``rows_b`` rows starting at (top, left)."""
    i = np.arange(n)
    return np.stack([top + i % rows_b, left + i // rows_b], axis=1)


def group_cells(rows: int, cols: int, n: int, rows_b: int) -> tuple[np.ndarray, np.ndarray]:
    width = -(-n // rows_b)
    top = (rows - rows_b) // 2
    starts = formation(n, rows_b, top, 1)
    goals = formation(n, rows_b, top, cols - 1 - width)
    return starts, goals


def zone_mask(shape: tuple[int, int], cells: np.ndarray) -> np.ndarray:
    """The formation's bounding box plus a one-cell margin."""
    mask = np.zeros(shape, dtype=bool)
    r0, c0 = cells.min(axis=0) - 1
    r1, c1 = cells.max(axis=0) + 2
    mask[max(r0, 0):r1, max(c0, 0):c1] = True
    return mask


def _locally_safe(obstacles: np.ndarray, r: int, c: int) -> bool:
    """True if the free 4-neighbours of (r, c) stay joined through its free 8-ring.

    Then blocking (r, c) cannot split the free space (every path through it has a detour
    around it); False only means "unsure" and the caller labels the whole grid.
    """
    h, w = obstacles.shape
    ring = [(-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1)]
    free = [0 <= r + dr < h and 0 <= c + dc < w and not obstacles[r + dr, c + dc] for dr, dc in ring]
    orth = [k for k in (1, 3, 5, 7) if free[k]]
    if len(orth) <= 1:
        return True
    # walk the ring: orthogonal cells are ring-adjacent to their two corner cells only
    seen = {orth[0]}
    stack = [orth[0]]
    while stack:
        k = stack.pop()
        for j in ((k - 1) % 8, (k + 1) % 8):
            if free[j] and j not in seen:
                seen.add(j)
                stack.append(j)
    return all(k in seen for k in orth)


def connected_fill(shape: tuple[int, int], keep_free: np.ndarray, count: int, seed: int) -> np.ndarray:
    """Block ``count`` cells outside ``keep_free`` in random order, skipping any that split the free space."""
    rng = np.random.default_rng(seed)
    obstacles = np.zeros(shape, dtype=bool)
    placed = 0
    for cell in rng.permutation(np.flatnonzero(~keep_free.ravel())):
        r, c = divmod(int(cell), shape[1])
        safe = _locally_safe(obstacles, r, c)
        obstacles[r, c] = True
        if not safe and connected_components(obstacles, 4).max() != 0:
            obstacles[r, c] = False
            continue
        placed += 1
        if placed == count:
            return obstacles
    raise SystemExit(f"only {placed} of {count} obstacles fit without splitting the free space")


def generated(rows: int, cols: int, n: int, rows_b: int, count: int, seed: int) -> World:
    starts, goals = group_cells(rows, cols, n, rows_b)
    keep = zone_mask((rows, cols), starts) | zone_mask((rows, cols), goals)
    return World(connected_fill((rows, cols), keep, count, seed), starts, goals)


def hand_made_6_4() -> World:
    rows, cols = 20, 120
    starts, goals = group_cells(rows, cols, 4, 2)
    cells: list[tuple[int, int]] = []
    cells += [(r, 60) for r in range(4, 16)]  # pocket: back wall, 12
    cells += [(r, c) for r in (4, 15) for c in range(50, 60)]  # pocket: arms, 20
    cells += [(r, 30) for r in range(0, 12)]  # upper baffle, 12
    cells += [(r, 90) for r in range(8, 20)]  # lower baffle, 12
    cells += [(r, 104) for r in range(0, 7)] + [(r, 104) for r in range(13, 20)]  # gate to the goal, 14
    cells += [(r, 15 + r) for r in range(12, 18)]  # lower-left diagonal, 6
    cells += [(r, 76 - r) for r in range(0, 5)]  # upper-middle diagonal, 5
    obstacles = np.zeros((rows, cols), dtype=bool)
    for r, c in cells:
        assert not obstacles[r, c], (r, c)
        obstacles[r, c] = True
    assert obstacles.sum() == 81, obstacles.sum()
    return World(obstacles, starts, goals)


COMMON = "The figure is not in the text; see configs/worlds/_make_group_worlds.py for how it was rebuilt."


def worlds() -> dict[str, tuple[World, str, str]]:
    w62 = generated(50, 160, 15, 5, 2000, seed=62)
    return {
        "group-6-1": (
            generated(20, 50, 5, 3, 500, seed=61),
            "Five robots start as a group on the left and finish in the same formation on the right "
            "of a dense random world: 500 obstacle cells (half the grid) placed so that the free "
            "space stays connected, which leaves a maze of narrow, winding passages.",
            "Section 6.1, Fig. 6.1 'Specific world 1', Tables 6.1, 6.6, 6.12, 6.14: R = 20, C = 50, "
            "N = 5, number of obstacles = 500. " + COMMON,
        ),
        "group-6-2": (
            w62,
            "Fifteen robots start as a 5 x 3 group on the left and finish in the same formation on the "
            "right of a large random world with 2000 obstacle cells (25 %), free space connected.",
            "Section 6.1, Fig. 6.2 'Specific world 2', Tables 6.2, 6.5, 6.13: R = 50, C = 160, N = 15, "
            "number of obstacles = 2000. " + COMMON,
        ),
        "group-6-3": (
            World(w62.obstacles, w62.starts[:7], w62.goals[:7]),
            "World 6.2's grid with the first seven robots of its formation (a 5 + 2 group).",
            "Section 6.1, Fig. 6.3 'Specific world 3 (the same world like for 6.2)', Table 6.3: R = 50, "
            "C = 160, N = 7, number of obstacles = 2000. " + COMMON,
        ),
        "group-6-4": (
            hand_made_6_4(),
            "Four robots in a 2 x 2 group cross a long, mostly open world. A U-shaped pocket opens "
            "towards them on their straight line to the goal, so a robot that follows the heuristic "
            "walks in and has to turn back; staggered walls and a gate before the goal make the route "
            "weave.",
            "Section 6.1, Fig. 6.4 'Specific world 4', Table 6.4: R = 20, C = 120, N = 4, number of "
            "obstacles = 81; the hand-made world of chapter 6. " + COMMON,
        ),
    }


def _quoted(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def render(name: str, world: World, description: str, thesis: str) -> str:
    body = "".join("  " + line + "\n" for line in to_ascii(world).splitlines())
    return (f"# Written by _make_group_worlds.py; edit the script, not this file.\n"
            f"name: {name}\ndescription: {_quoted(description)}\nthesis: {_quoted(thesis)}\n"
            f"map: |\n{body}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if a committed file differs")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    stale = []
    for name, (world, description, thesis) in worlds().items():
        path = args.out / f"{name}.yaml"
        text = render(name, world, description, thesis)
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                stale.append(path.name)
        else:
            path.write_text(text, encoding="utf-8")
            print(f"wrote {path} ({world.rows} x {world.cols}, N = {world.n_robots}, "
                  f"{world.n_obstacles} obstacles)")
    if stale:
        print("out of date: " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
