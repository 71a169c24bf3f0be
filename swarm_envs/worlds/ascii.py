"""ASCII maps: the readable form of a world, used by the YAML world files and the tests.

Accepted characters (nothing else, not even inside a row):

* ``.`` free cell,
* ``@`` or ``#`` blocked cell,
* ``A``..``Z`` a free cell holding robot 0, 1, ...'s start, ``a``..``z`` its goal.

Robot ``k`` is letter ``chr(ord("A") + k)``: the letters used must be contiguous from ``A``
and every start letter needs its goal letter (and the other way round), each exactly once.
MovingAI's other terrain characters (``T``, ``O``, ``W``, ``G``, ``S``) are *not* accepted
here because they are robot letters; MovingAI maps go through ``load_movingai_map``.

Instead of letters, robots can be given as ``robots=[((r, c), (r, c)), ...]`` start/goal
pairs on a letter-free map (for more than 26 robots, or to keep a map reusable). A map may
hold no robots at all (a bare map); the YAML loader demands at least one.

Leading and trailing blank lines, trailing whitespace and indentation common to all rows are
ignored, so a triple-quoted string can be indented with the code. Errors are WorldError
with the line and column (1-based, in the text as given).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from swarm_envs.worlds.world import World, WorldError

FREE = "."
BLOCKED = "@#"
MAX_LETTER_ROBOTS = 26

Locator = Callable[[int, int], str]


def _default_locator(line: int, col: int) -> str:
    return f"line {line + 1}, column {col + 1}"


def from_ascii(text: str, name: str = "", robots: Sequence | None = None) -> World:
    """Parse an ASCII map (see the module docstring) into a World."""
    return parse_ascii(text, name=name, robots=robots)


def parse_ascii(
    text: str,
    name: str = "",
    robots: Sequence | None = None,
    locate: Locator = _default_locator,
    prefix: str = "",
) -> World:
    """``from_ascii`` with a custom ``locate(line, col)`` (0-based in ``text``) and message prefix.

    The YAML loader passes a locator that turns map rows into file lines and columns.
    """
    if not isinstance(text, str):
        raise WorldError(f"{prefix}map must be a string, got {type(text).__name__}")
    lines = text.splitlines()
    content = [i for i, line in enumerate(lines) if line.strip()]
    if not content:
        raise WorldError(f"{prefix}map is empty")
    first, last = content[0], content[-1]
    rows = [lines[i].rstrip() for i in range(first, last + 1)]
    indent = min(len(row) - len(row.lstrip(" ")) for row in rows if row)
    width = None
    grid: list[list[bool]] = []
    starts: dict[str, tuple[int, int, str]] = {}
    goals: dict[str, tuple[int, int, str]] = {}
    for r, raw in enumerate(rows):
        line_no = first + r
        row = raw[indent:]
        if not row:
            raise WorldError(f"{prefix}{locate(line_no, 0)}: empty row inside the map")
        if width is None:
            width = len(row)
        elif len(row) != width:
            raise WorldError(
                f"{prefix}{locate(line_no, indent)}: ragged rows: this row has {len(row)} cells, "
                f"the first row has {width}"
            )
        cells = []
        for c, ch in enumerate(row):
            where = locate(line_no, indent + c)
            if ch == FREE:
                cells.append(False)
            elif ch in BLOCKED:
                cells.append(True)
            elif "A" <= ch <= "Z" or "a" <= ch <= "z":
                table = starts if ch.isupper() else goals
                if ch in table:
                    raise WorldError(f"{prefix}{where}: letter {ch!r} appears twice (first at "
                                     f"{table[ch][2]})")
                table[ch] = (r, c, where)
                cells.append(False)
            else:
                raise WorldError(
                    f"{prefix}{where}: unknown character {ch!r}; a map holds only '.' (free), "
                    f"'@' or '#' (blocked), 'A'-'Z' (starts) and 'a'-'z' (goals)"
                )
        grid.append(cells)
    obstacles = np.array(grid, dtype=bool)

    if starts or goals:
        if robots is not None:
            letter, (_, _, where) = next(iter({**starts, **goals}.items()))
            raise WorldError(f"{prefix}robots given twice: as letters in the map ({letter!r} at {where}) "
                             f"and as a robots list; use one or the other")
        for upper, (_, _, where) in starts.items():
            if upper.lower() not in goals:
                raise WorldError(f"{prefix}{where}: start {upper!r} has no goal {upper.lower()!r}")
        for lower, (_, _, where) in goals.items():
            if lower.upper() not in starts:
                raise WorldError(f"{prefix}{where}: goal {lower!r} has no start {lower.upper()!r}")
        used = sorted(starts)
        for k, letter in enumerate(used):
            expected = chr(ord("A") + k)
            if letter != expected:
                raise WorldError(
                    f"{prefix}{starts[letter][2]}: robot letters must be contiguous from 'A': "
                    f"{expected!r}/{expected.lower()!r} is missing but {letter!r} is used"
                )
        start_cells = [starts[u][:2] for u in used]
        goal_cells = [goals[u.lower()][:2] for u in used]
    elif robots is not None:
        start_cells, goal_cells = _robot_pairs(robots, prefix)
    else:
        start_cells, goal_cells = [], []
    try:
        return World(obstacles, np.array(start_cells, dtype=np.int64).reshape(-1, 2),
                     np.array(goal_cells, dtype=np.int64).reshape(-1, 2), name=name)
    except WorldError as exc:
        raise WorldError(f"{prefix}{exc}", robot=exc.robot, kind=exc.kind) from None


def _robot_pairs(robots, prefix: str) -> tuple[list, list]:
    if isinstance(robots, (str, bytes)) or not isinstance(robots, Sequence):
        raise WorldError(f"{prefix}robots must be a list of (start, goal) pairs, got {robots!r}")
    starts, goals = [], []
    for i, pair in enumerate(robots):
        try:
            (sr, sc), (gr, gc) = pair
            cells = [sr, sc, gr, gc]
        except (TypeError, ValueError):
            raise WorldError(f"{prefix}robots[{i}] must be ((row, col), (row, col)), got {pair!r}") from None
        for v in cells:
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise WorldError(f"{prefix}robots[{i}] must hold integer cells, got {pair!r}")
        starts.append((int(sr), int(sc)))
        goals.append((int(gr), int(gc)))
    return starts, goals


def to_ascii(world: World) -> str:
    """The ASCII map of ``world`` (``.`` free, ``@`` blocked, letters for robots), newline-terminated.

    ``from_ascii(to_ascii(w)) == w``. WorldError for more than 26 robots, or when one cell
    holds two letters (a robot starting on its own or another robot's goal).
    """
    label = f"world {world.name!r}" if world.name else "world"
    if world.n_robots > MAX_LETTER_ROBOTS:
        raise WorldError(f"{label}: {world.n_robots} robots do not fit the letters A-Z; "
                         f"use a robots list instead")
    chars = np.where(world.obstacles, BLOCKED[0], FREE).astype("<U1")
    for i in range(world.n_robots):
        for cells, base in ((world.starts, "A"), (world.goals, "a")):
            r, c = (int(v) for v in cells[i])
            if chars[r, c] != FREE:
                raise WorldError(f"{label}: cell ({r}, {c}) holds both {str(chars[r, c])!r} and "
                                 f"{chr(ord(base) + i)!r}; it has no ASCII form", robot=i)
            chars[r, c] = chr(ord(base) + i)
    return "".join("".join(row) + "\n" for row in chars)
