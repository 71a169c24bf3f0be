"""Thesis chapter 3 comparison: Dijkstra against A*, and weighted A* (eq. 3.9), on the thesis' worlds.

Runs ``configs/experiments/ch3_search.yaml`` and prints markdown tables: per world and
planner the median over seeds of the planning time for all robots, the expanded nodes (the
thesis' "iterations") summed over the robots and the path steps per robot, next to the
thesis' single MATLAB runs (Tables 3.4, 3.5); then A* for each weight ``a`` (Tables 3.6, 3.7).

Each robot is planned alone on the static obstacles (no controller, no other robots), so a
step count here is a single-robot path length; the thesis' Table 3.5 counts its controller's
iterations, which include waiting (and is missing for Dijkstra on world 2.5 for a deadlock).
Times are wall times of the ``plan`` call (input checks included), the minimum over
``search.repeats`` runs per robot, with the kernels loaded beforehand; the thesis timed MATLAB.

    python benchmarks/ch3_search.py [--config PATH] [--seeds N]

A world whose catalog entry does not exist (yet) is skipped with a note, not an error.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from swarm_envs.planning import PLANNERS, GridGraph, plan  # noqa: E402
from swarm_envs.worlds import World, WorldError, list_named, resolve  # noqa: E402

DEFAULT_CONFIG = REPO / "configs" / "experiments" / "ch3_search.yaml"
TOP_FIELDS = ("name", "description", "seeds", "max_steps", "env", "worlds", "search")
ENV_FIELDS = ("connectivity", "corner_cutting")
SEARCH_FIELDS = ("planners", "weights", "repeats")

# Thesis Tables 3.4 (time [s]) and 3.5 (steps) by catalog world: {planner kind: (time, steps)}.
THESIS_3_4_5 = {
    "thesis-10x20-n4": ("2.1", {"dijkstra": (0.0453, 20), "astar": (0.086583, 22)}),
    "thesis-10x20-n5": ("2.2", {"dijkstra": (0.05293, 20), "astar": (0.079604, 23)}),
    "thesis-10x20-n7": ("2.3", {"dijkstra": (0.103757, 21), "astar": (0.079153, 20)}),
    "crossing-flows": ("2.4", {"dijkstra": (0.045081, 19), "astar": (0.07244, 20)}),
    "corridor-head-on": ("2.5", {"dijkstra": (0.052099, None), "astar": (0.078, 10)}),
}
# Tables 3.6 / 3.7, world 2.2: a -> (time [s], steps)
THESIS_3_6_7 = {0.0: (0.099879, 44), 0.2: (0.092834, 48), 0.5: (0.079604, 23), 0.8: (0.070011, 21),
                1.0: (0.071817, 21)}


class ConfigError(ValueError):
    """An experiment file that cannot run; the message names the file and the field."""


@dataclass(frozen=True)
class PlannerEntry:
    name: str
    planner: str
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Config:
    name: str
    seeds: tuple[int, ...]
    connectivity: int
    corner_cutting: bool
    worlds: tuple[tuple[str, str], ...]  # (label, world source)
    planners: tuple[PlannerEntry, ...]
    a_values: tuple[float, ...]
    a_worlds: tuple[str, ...]
    a_options: dict
    repeats: int


# -- config ------------------------------------------------------------------------------------
def _mapping(value: Any, where: str, allowed: tuple, source: str) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: field {where!r} must be a mapping, got {type(value).__name__}")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        prefix = f"{where}." if where else ""
        raise ConfigError(f"{source}: unknown field {prefix}{unknown[0]!r} (allowed: {', '.join(allowed)})")
    return value


def _int(value: Any, where: str, minimum: int, source: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{source}: field {where!r} must be an integer >= {minimum}, got {value!r}")
    return value


def _str(value: Any, where: str, source: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"{source}: field {where!r} must be a non-empty string, got {value!r}")
    return value


def _seeds(value: Any, source: str) -> tuple[int, ...]:
    if isinstance(value, list):
        if not value:
            raise ConfigError(f"{source}: field 'seeds' is an empty list")
        return tuple(_int(s, f"seeds[{i}]", 0, source) for i, s in enumerate(value))
    value = _mapping(value, "seeds", ("start", "count"), source)
    start = _int(value.get("start", 0), "seeds.start", 0, source)
    count = _int(value.get("count"), "seeds.count", 1, source)
    return tuple(range(start, start + count))


def _options(value: Any, where: str, source: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: field {where!r} must be a mapping of options, got {value!r}")
    return dict(value)


def _probe(planner: str, options: dict, where: str, source: str) -> None:
    """Run the planner once on a 2 x 2 grid, so a misspelt option fails at load time, not mid-run."""
    try:
        plan(GridGraph(np.zeros((2, 2), dtype=bool)), (0, 0), (1, 1), planner=planner, **options)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{source}: field {where!r}: {err}") from None


def parse_config(data: Any, source: str = "<config>") -> Config:
    data = _mapping(data, "", TOP_FIELDS, source)
    for key in ("seeds", "worlds", "search"):
        if key not in data:
            raise ConfigError(f"{source}: missing field {key!r}")
    seeds = _seeds(data["seeds"], source)
    env = _mapping(data.get("env") or {}, "env", ENV_FIELDS, source)
    connectivity = env.get("connectivity", 8)
    if connectivity not in (4, 8) or isinstance(connectivity, bool):
        raise ConfigError(f"{source}: field 'env.connectivity' must be 4 or 8, got {connectivity!r}")
    corner_cutting = env.get("corner_cutting", False)
    if not isinstance(corner_cutting, bool):
        raise ConfigError(f"{source}: field 'env.corner_cutting' must be true or false, "
                          f"got {corner_cutting!r}")
    if not isinstance(data["worlds"], list) or not data["worlds"]:
        raise ConfigError(f"{source}: field 'worlds' must be a non-empty list")
    worlds = []
    for i, entry in enumerate(data["worlds"]):
        entry = _mapping(entry, f"worlds[{i}]", ("name", "world"), source)
        label = _str(entry.get("name"), f"worlds[{i}].name", source)
        if label in {w[0] for w in worlds}:
            raise ConfigError(f"{source}: field 'worlds[{i}].name': duplicate world name {label!r}")
        worlds.append((label, _str(entry.get("world"), f"worlds[{i}].world", source)))
    search = _mapping(data["search"], "search", SEARCH_FIELDS, source)
    if not isinstance(search.get("planners"), list) or not search["planners"]:
        raise ConfigError(f"{source}: field 'search.planners' must be a non-empty list")
    planners = []
    for i, entry in enumerate(search["planners"]):
        where = f"search.planners[{i}]"
        entry = _mapping(entry, where, ("name", "planner", "options"), source)
        name = _str(entry.get("name"), f"{where}.name", source)
        kind = entry.get("planner")
        if kind not in PLANNERS:
            raise ConfigError(f"{source}: field '{where}.planner' must be one of {PLANNERS}, got {kind!r}")
        options = _options(entry.get("options"), f"{where}.options", source)
        _probe(kind, options, f"{where}.options", source)
        planners.append(PlannerEntry(name, kind, options))
    weights = _mapping(search.get("weights") or {}, "search.weights", ("a", "worlds", "options"), source)
    a_values = weights.get("a", [])
    if not isinstance(a_values, list) or any(
        isinstance(a, bool) or not isinstance(a, (int, float)) or not 0.0 <= a <= 1.0 for a in a_values
    ):
        raise ConfigError(f"{source}: field 'search.weights.a' must be a list of numbers in [0, 1], "
                          f"got {a_values!r}")
    a_worlds = weights.get("worlds", [label for label, _ in worlds])
    known = [label for label, _ in worlds]
    if not isinstance(a_worlds, list) or any(w not in known for w in a_worlds):
        raise ConfigError(f"{source}: field 'search.weights.worlds' must list names from 'worlds' "
                          f"({', '.join(known)}), got {a_worlds!r}")
    a_options = _options(weights.get("options"), "search.weights.options", source)
    if "a" in a_options:
        raise ConfigError(f"{source}: field 'search.weights.options' must not set 'a' (it is swept)")
    _probe("astar", {**a_options, "a": 0.5}, "search.weights.options", source)
    repeats = _int(search.get("repeats", 1), "search.repeats", 1, source)
    name = data.get("name", Path(source).stem)
    return Config(_str(name, "name", source), seeds, connectivity, corner_cutting, tuple(worlds),
                  tuple(planners), tuple(float(a) for a in a_values), tuple(a_worlds), a_options, repeats)


def load_config(path: str | Path) -> Config:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: cannot read the experiment: {err}") from None
    return parse_config(data, str(path))


# -- running ---------------------------------------------------------------------------------
@dataclass
class WorldRun:
    """One planner on one world and seed: sums over robots and per-robot path steps."""

    seconds: float
    expanded: int
    steps: list[int]
    costs: list[float]
    unreachable: int


def run_planner(world: World, grid: GridGraph, planner: str, options: dict, repeats: int) -> WorldRun:
    seconds = 0.0
    expanded = 0
    steps, costs = [], []
    unreachable = 0
    for start, goal in zip(world.starts, world.goals, strict=True):
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = plan(grid, start, goal, planner=planner, **options)
            best = min(best, time.perf_counter() - t0)
        seconds += best
        expanded += res.expanded
        if res.found:
            steps.append(res.steps)
            costs.append(res.cost)
        else:
            unreachable += 1
    return WorldRun(seconds, expanded, steps, costs, unreachable)


def world_for(source: str, seed: int) -> World | None:
    try:
        world = resolve(source, seed=seed)
    except WorldError:
        looks_like_name = ":" not in source and not source.endswith((".yaml", ".yml"))
        if looks_like_name and source not in list_named():
            return None  # catalog entry not there (yet): skipped, reported by the caller
        raise
    return world


def median(values) -> float:
    values = list(values)
    return statistics.median(values) if values else math.nan


def fmt(value: float, digits: int = 3) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(DEFAULT_CONFIG))
    parser.add_argument("--seeds", type=int, default=None, help="override seeds.count (keeps seeds.start)")
    args = parser.parse_args(argv)
    try:
        cfg = load_config(args.config)
    except ConfigError as err:
        raise SystemExit(str(err)) from None
    seeds = cfg.seeds if args.seeds is None else tuple(range(cfg.seeds[0], cfg.seeds[0] + args.seeds))

    print(f"# {cfg.name}: {len(seeds)} seeds ({seeds[0]}..{seeds[-1]}), {cfg.connectivity}-connected, "
          f"corner cutting {'on' if cfg.corner_cutting else 'off'}, timing = min of {cfg.repeats} runs\n")
    runs: dict[tuple[str, str], list[WorldRun]] = {}
    a_runs: dict[tuple[str, float], list[WorldRun]] = {}
    optimal: dict[str, list[list[float]]] = {}
    skipped = []
    for label, source in cfg.worlds:
        for seed in seeds:
            world = world_for(source, seed)
            if world is None:
                skipped.append((label, source))
                break
            grid = GridGraph.from_world(world, cfg.connectivity, cfg.corner_cutting)
            per_seed_opt = run_planner(world, grid, "dijkstra", {"queue": "heap"}, 1).costs
            optimal.setdefault(label, []).append(per_seed_opt)
            for p in cfg.planners:
                runs.setdefault((label, p.name), []).append(run_planner(world, grid, p.planner, p.options,
                                                                        cfg.repeats))
            if label in cfg.a_worlds:
                for a in cfg.a_values:
                    a_runs.setdefault((label, a), []).append(
                        run_planner(world, grid, "astar", {**cfg.a_options, "a": a}, cfg.repeats))
    for label, source in skipped:
        catalog = ", ".join(list_named()) or "empty"
        print(f"note: world {label!r} ({source}) is not in the catalog ({catalog}): skipped\n")

    print("## Tables 3.4 / 3.5: Dijkstra vs A* (medians over seeds)\n")
    print("| world | planner | time, all robots [ms] | expanded (all robots) | steps / robot | max steps "
          "| cost / optimal | thesis time [s] | thesis steps |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    sources = dict(cfg.worlds)
    for label, _ in cfg.worlds:
        for p in cfg.planners:
            rs = runs.get((label, p.name))
            if not rs:
                continue
            thesis = THESIS_3_4_5.get(sources[label], (None, {}))[1].get(p.planner)
            ratio = [sum(r.costs) / sum(o) for r, o in zip(rs, optimal[label], strict=True) if sum(o) > 0]
            row = [label, p.name, fmt(1000 * median(r.seconds for r in rs)),
                   fmt(median(r.expanded for r in rs), 0),
                   fmt(median(float(np.mean(r.steps)) for r in rs), 2),
                   fmt(median(max(r.steps) for r in rs), 0), fmt(median(ratio), 4),
                   fmt(thesis[0], 4) if thesis else "", (str(thesis[1]) if thesis[1] is not None else "-")
                   if thesis else ""]
            unreachable = sum(r.unreachable for r in rs)
            if unreachable:
                row[1] += f" ({unreachable} robots unreachable)"
            print("| " + " | ".join(row) + " |")

    if a_runs:
        print("\n## Tables 3.6 / 3.7: A* with f = 2((1-a) g + a h) (medians over seeds)\n")
        opts = ", ".join(f"{k}={v}" for k, v in cfg.a_options.items())
        print(f"options: {opts or 'defaults'}; a < 0.5 conservative, a > 0.5 liberal "
              "(cost bound a/(1-a) x optimal)\n")
        print("| world | a | approach | time, all robots [ms] | expanded | steps / robot | max steps "
              "| cost / optimal | thesis time [s] | thesis steps |")
        print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
        for label in cfg.a_worlds:
            for a in cfg.a_values:
                rs = a_runs.get((label, a))
                if not rs:
                    continue
                approach = "plain" if a == 0.5 else ("conservative" if a < 0.5 else "liberal")
                thesis = THESIS_3_6_7.get(a) if sources[label] == "thesis-10x20-n5" else None
                ratio = [sum(r.costs) / sum(o) for r, o in zip(rs, optimal[label], strict=True) if sum(o) > 0]
                print("| " + " | ".join([
                    label, f"{a:g}", approach, fmt(1000 * median(r.seconds for r in rs)),
                    fmt(median(r.expanded for r in rs), 0),
                    fmt(median(float(np.mean(r.steps)) for r in rs), 2),
                    fmt(median(max(r.steps) for r in rs), 0), fmt(median(ratio), 4),
                    fmt(thesis[0], 4) if thesis else "", str(thesis[1]) if thesis else ""]) + " |")


if __name__ == "__main__":
    main()
