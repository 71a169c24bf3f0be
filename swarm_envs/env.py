"""The swarm environment: a PettingZoo ParallelEnv over a grid world.

All robots act at once; the joint move is resolved by ``core.dynamics``, observations are
gathered by ``core.observations``, episode metrics kept by ``core.metrics``. Following
PettingZoo's own environments, this module exposes ``parallel_env`` (the native form),
``env`` (the AEC form through PettingZoo's conversion, with the usual wrappers) and
``raw_env`` (the AEC form without wrappers).
"""

from __future__ import annotations

import os
from collections import deque
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils import wrappers
from pettingzoo.utils.conversions import parallel_to_aec_wrapper

from swarm_envs import actions as action_table
from swarm_envs.config import ConfigError, EnvConfig
from swarm_envs.core.dynamics import JointStepper
from swarm_envs.core.metrics import EpisodeMetrics
from swarm_envs.core.observations import CHANNELS, ObservationBuilder
from swarm_envs.core.rewards import base_rewards
from swarm_envs.core.state import TablesCache, WorldTables
from swarm_envs.worlds.world import World

# Grids up to this many cells keep a table of (row, col) tuples for the infos (~60 bytes a cell).
_CELL_TUPLES_MAX = 512 * 512


def _resolve_world_source(world: Any):
    """A World, or an object with ``sample(seed)``, ``n_robots`` and ``shape`` (a WorldSpec)."""
    if isinstance(world, World):
        return world
    if isinstance(world, (str, os.PathLike)):
        from swarm_envs.worlds import resolve

        return resolve(world)
    if all(hasattr(world, attr) for attr in ("sample", "n_robots", "shape")):
        return world
    raise ConfigError(f"world must be a World, a WorldSpec or a string naming one, got {world!r}")


class SwarmParallelEnv(ParallelEnv):
    """N robots on an R x C grid, moving at once; see the README for actions and observations."""

    metadata = {
        "name": "swarm_v0",
        "render_modes": ["rgb_array", "human"],
        "render_fps": 8,
        "is_parallelizable": True,
    }

    def __init__(self, config: EnvConfig | None = None, **kwargs: Any) -> None:
        if config is None:
            config = EnvConfig(**kwargs)
        elif kwargs:
            config = config.replace(**kwargs)
        self.config = config
        self.render_mode = config.render_mode
        self._source = _resolve_world_source(config.world)
        n = self._source.n_robots
        h, w = self._source.shape
        self.n_robots = n
        self.grid_shape = (int(h), int(w))
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agent_name_mapping = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents: list[str] = []

        self._deltas = action_table.deltas(config.connectivity)
        self._move_costs = action_table.move_costs(config.connectivity)
        size = 2 * config.obs_radius + 1
        # One space object per agent, so that each can be seeded on its own.
        self._obs_spaces = {
            a: spaces.Box(0.0, 1.0, shape=(len(CHANNELS), size, size), dtype=np.float32)
            for a in self.possible_agents
        }
        self._act_spaces = {a: spaces.Discrete(len(self._deltas)) for a in self.possible_agents}
        self._space_seeds: dict[str, int] = {}  # agent -> seed its spaces get on first use
        self.state_space = spaces.Box(0.0, 1.0, shape=(3, int(h), int(w)), dtype=np.float32)

        self._cache = TablesCache()
        self._np_random, _ = seeding.np_random(None)
        self._tables: WorldTables | None = None
        self._cell_tuples: list[tuple[int, int]] | None = None  # (row, col) of each cell, from the 1st reset
        self._renderer = None
        self._window = None
        self._trail: deque[np.ndarray] = deque(maxlen=max(config.trail_length, 1))

    # -- spaces ----------------------------------------------------------------------------
    def observation_space(self, agent: str) -> spaces.Space:
        self._seed_spaces_of(agent)
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        self._seed_spaces_of(agent)
        return self._act_spaces[agent]

    def _seed_spaces_of(self, agent: str) -> None:
        """Seed an agent's spaces on first use after ``reset(seed)``: seeding a thousand spaces
        up front costs ~25 ms a reset, and most training loops never sample from them."""
        pending = self._space_seeds
        if pending and agent in pending:
            s = pending.pop(agent)
            self._act_spaces[agent].seed(s)
            self._obs_spaces[agent].seed(s)

    # -- world -----------------------------------------------------------------------------
    @property
    def world(self) -> World:
        """The world of the current episode (after ``reset``)."""
        if self._tables is None:
            raise RuntimeError("call reset() before reading the world")
        return self._world

    @property
    def tables(self) -> WorldTables:
        """Per-world tables of the current episode: grid graph, move masks, distance maps."""
        if self._tables is None:
            raise RuntimeError("call reset() first")
        return self._tables

    @property
    def positions(self) -> np.ndarray:
        """(N, 2) current cells of all robots (finished robots keep their last cell); a copy."""
        return self._pos.copy()

    @property
    def goals(self) -> np.ndarray:
        return self._world.goals

    @property
    def present(self) -> np.ndarray:
        """(N,) bool: robots on the grid (False once a robot finished in "finish" mode); a copy."""
        return self._present.copy()

    @property
    def step_count(self) -> int:
        return self._t

    # -- episode ---------------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._np_random, _ = seeding.np_random(seed)
            self._space_seeds = {a: seed + i for i, a in enumerate(self.possible_agents)}
        options = options or {}
        world = options.get("world")
        if world is None:
            if isinstance(self._source, World):
                world = self._source
            else:
                world = self._source.sample(int(self._np_random.integers(2**63 - 1)))
        if not isinstance(world, World):
            raise ConfigError(f"options['world'] must be a World, got {type(world).__name__}")
        if world.n_robots != self.n_robots or world.shape != self.grid_shape:
            raise ConfigError(
                f"world {world.name!r} has {world.n_robots} robots on {world.shape[0]} x {world.shape[1]}; "
                f"this environment was built for {self.n_robots} on "
                f"{self.grid_shape[0]} x {self.grid_shape[1]}"
            )
        cfg = self.config
        self._world = world
        tables = self._cache.get(world, cfg.connectivity, cfg.corner_cutting)
        if tables is not self._tables:  # the same world again keeps its padded grids and scratch
            self._obs_builder = ObservationBuilder(world.obstacles, cfg.obs_radius, tables.grid.deltas,
                                                   tables.first_moves)
            self._stepper = JointStepper(tables.move_masks, self._deltas)
        self._tables = tables
        self._goal_cells = [tuple(g) for g in world.goals.tolist()]
        h, w = self.grid_shape
        if self._cell_tuples is None and h * w <= _CELL_TUPLES_MAX:
            self._cell_tuples = [(r, c) for r in range(h) for c in range(w)]
        n = self.n_robots
        self._pos = world.starts.astype(np.int64).copy()
        self._present = np.ones(n, dtype=bool)
        self._occ = np.full(world.shape, -1, dtype=np.int64)
        self._occ[self._pos[:, 0], self._pos[:, 1]] = np.arange(n)
        self._t = 0
        self._refused = np.zeros(n, dtype=bool)
        self._metrics = EpisodeMetrics(n, float(self._tables.start_distances.sum()))
        self._metrics.start(self._at_goal())
        self.agents = list(self.possible_agents)
        self._live = np.arange(n)
        if cfg.on_goal == "finish":
            self._finish(self._at_goal())
        self._trail.clear()
        if self._renderer is not None and self._renderer_world != world:
            self._renderer = None  # the static background is drawn once per world
        if self.render_mode is not None:
            self._trail.append(self._pos.copy())
        self._at_goal_now = self._at_goal()
        self._on_goal = (self._pos == world.goals).all(axis=1)
        obs, infos = self._observe(self.agents, self._live)
        if self.render_mode == "human":
            self.render()
        return obs, infos

    def step(self, actions: dict[str, int]):
        if not self.agents:
            raise RuntimeError("the episode is over: call reset() before step()")
        cfg, rw = self.config, self.config.rewards
        live, rows = self.agents, self._live
        acted = self._present.copy()
        joint = self._joint_action(actions, acted)

        at_goal_before = self._at_goal_now
        previous = self._pos.copy() if rw.progress else None
        moved = self._stepper.apply(self._pos, joint, acted, self._occ)
        self._t += 1
        refused, self._on_goal, at_goal_after = self._metrics.record(
            acted, joint, moved, self._move_costs, self._pos, self._world.goals, at_goal_before)
        self._refused = refused

        reward = base_rewards(rw, refused, at_goal_before, at_goal_after, acted)
        if rw.progress:
            dmaps = self._tables.distance_maps
            idx = np.arange(self.n_robots)
            before = dmaps[idx, previous[:, 0], previous[:, 1]]
            after = dmaps[idx, self._pos[:, 0], self._pos[:, 1]]
            reward += np.where(acted, rw.progress * (before - after), 0.0)

        truncate = self._t >= cfg.max_steps
        if cfg.on_goal == "stay":
            solved = bool(at_goal_after.all())  # everyone is on the grid in "stay" mode
            terminated = dict.fromkeys(live, solved)
            if solved and rw.success:
                reward += np.where(acted, rw.success, 0.0)
            truncated = dict.fromkeys(live, truncate and not solved)
            keep = None if not (solved or truncate) else np.zeros(len(rows), dtype=bool)
            self._at_goal_now = at_goal_after
        else:
            arrived = at_goal_after  # robots that acted and stand on their goal
            gone = arrived[rows]
            terminated = dict(zip(live, gone.tolist(), strict=True))
            self._finish(arrived)
            if not self._present.any() and rw.success:
                reward += np.where(acted, rw.success, 0.0)
            truncated = dict(zip(live, (~gone & truncate).tolist(), strict=True))
            keep = None if not (truncate or gone.any()) else ~gone & (not truncate)
            self._at_goal_now = at_goal_after & self._present

        if self.render_mode is not None:
            self._trail.append(self._pos.copy())
        obs, infos = self._observe(live, rows)
        live_reward = reward[rows] if len(rows) < self.n_robots else reward
        rewards = dict(zip(live, live_reward.tolist(), strict=True))

        if keep is not None:  # someone left: the live list shrinks (a new list, as PettingZoo expects)
            self.agents = [a for a, k in zip(live, keep.tolist(), strict=True) if k]
            self._live = rows[keep]
        if not self.agents:
            summary = self.episode_metrics()
            for a in live:
                infos[a]["episode"] = dict(summary)
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminated, truncated, infos

    def _joint_action(self, actions: dict, present: np.ndarray) -> np.ndarray:
        """(N,) int64 actions; robots missing from ``actions`` or off the grid wait.

        The usual call names exactly the live agents in order with integer actions: that is
        checked and converted with array operations. Anything else takes the per-agent path,
        which also names the culprit when an agent or action is invalid.
        """
        n = self.n_robots
        if len(actions) == len(self.agents) and list(actions) == self.agents:
            values = np.asarray(list(actions.values()))
            if values.dtype.kind in "iufb":  # strings, objects, complex: the per-agent path decides
                if values.dtype.kind != "f" and values.dtype != np.int64:
                    values = values.astype(np.int64)
                joint = self._stepper.scatter(self._live, values, present)
                if joint is not None:
                    return joint
        joint = np.zeros(n, dtype=np.int64)
        for agent, action in actions.items():
            i = self.agent_name_mapping.get(agent)
            if i is None:
                raise ValueError(f"unknown agent {agent!r}; agents are robot_0 .. robot_{n - 1}")
            if not present[i]:
                continue
            a = int(action)
            if not 0 <= a < len(self._deltas) or a != action:
                raise ValueError(f"{agent}: action {action!r} is not in 0..{len(self._deltas) - 1}")
            joint[i] = a
        return joint

    def episode_metrics(self) -> dict:
        """Metrics of the episode so far (the same dict the last step puts in ``infos[a]["episode"]``)."""
        done = self._at_goal() | ~self._present
        summary = self._metrics.summary(done)
        summary["n_robots"] = self.n_robots
        summary["world"] = self._world.name
        return summary

    # -- pieces ----------------------------------------------------------------------------
    def _at_goal(self) -> np.ndarray:
        return (self._pos == self._world.goals).all(axis=1) & self._present

    def _finish(self, arrived: np.ndarray) -> None:
        """Take robots that reached their goal off the grid ("finish" mode)."""
        gone = arrived & self._present
        if gone.any():
            cells = self._pos[gone]
            self._occ[cells[:, 0], cells[:, 1]] = -1
            self._present &= ~gone

    def _observe(self, agents: list[str], rows: np.ndarray) -> tuple[dict, dict]:
        """Observations and infos of the listed agents (robot indices ``rows``).

        One kernel call writes every window and action mask into two arrays; each agent gets
        views of its rows, and its info dict is filled from whole-array ``tolist`` reads.
        """
        windows = self._obs_builder.build(self._pos, self._world.goals, self._present, rows)
        obs = dict(zip(agents, windows, strict=True))
        if len(rows) == self.n_robots:
            pos, goal_cells, on_goal, refused = self._pos, self._goal_cells, self._on_goal, self._refused
        else:
            pos, on_goal, refused = self._pos[rows], self._on_goal[rows], self._refused[rows]
            goal_cells = [self._goal_cells[i] for i in rows.tolist()]
        # Positions come from a table of (row, col) tuples, one per cell: immutable, so sharing
        # them is safe, and it spares the garbage collector a thousand new tuples per step.
        cells = self._cell_tuples
        if cells is not None:
            positions = list(map(cells.__getitem__, (pos[:, 0] * self.grid_shape[1] + pos[:, 1]).tolist()))
        else:
            positions = list(map(tuple, pos.tolist()))
        # Masks depend only on the cell (walls, obstacles, corners), so each agent gets the
        # read-only row of its cell's move code rather than a new array per agent and step.
        codes = self._tables.move_codes[pos[:, 0], pos[:, 1]].tolist()
        masks = list(map(self._tables.action_mask_views.__getitem__, codes))
        infos = {
            a: {"position": p, "goal": g, "at_goal": ag, "action_mask": m, "refused": rf}
            for a, p, g, ag, m, rf in zip(agents, positions, goal_cells, on_goal.tolist(), masks,
                                          refused.tolist(), strict=True)
        }
        return obs, infos

    def _observations(self, agents: list[str] | None = None) -> dict[str, np.ndarray]:
        """Observation dict of ``agents`` (default: the live ones), without infos; for tools and tests."""
        if agents is None:
            agents, rows = self.agents, self._live
        else:
            rows = np.array([self.agent_name_mapping[a] for a in agents], dtype=np.int64)
        windows = self._obs_builder.build(self._pos, self._world.goals, self._present, rows)
        return dict(zip(agents, windows, strict=True))

    def action_masks(self) -> np.ndarray:
        """(N, n_actions) int8: 1 for wait and for moves not blocked by walls, obstacles or corners."""
        return self._tables.action_mask_rows[self._tables.move_codes[self._pos[:, 0], self._pos[:, 1]]]

    def state(self) -> np.ndarray:
        """Global view (3, H, W) float32: obstacles, robots on the grid, goals of robots on the grid."""
        h, w = self.grid_shape
        s = np.zeros((3, h, w), dtype=np.float32)
        s[0] = self._world.obstacles
        p = self._pos[self._present]
        s[1, p[:, 0], p[:, 1]] = 1.0
        g = self._world.goals[self._present]
        s[2, g[:, 0], g[:, 1]] = 1.0
        return s

    # -- rendering -------------------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array' or 'human'."
            )
            return None
        if self._tables is None:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            from swarm_envs.render import FrameRenderer

            self._renderer = FrameRenderer(self._world.obstacles, self._world.starts, self._world.goals,
                                           cell_size=self.config.render_cell_size,
                                           trail_length=self.config.trail_length)
            self._renderer_world = self._world
        trail = np.stack(self._trail) if self._trail else np.zeros((0, self.n_robots, 2), np.int64)
        frame = self._renderer.draw(self._pos, self._present, trail)
        if self.render_mode == "human":
            if self._window is None:
                from swarm_envs.render import HumanWindow

                self._window = HumanWindow(title=f"swarm-envs: {self._world.name}")
            self._window.show(frame, fps=self.metadata["render_fps"])
            return None
        return frame

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None


def parallel_env(config: EnvConfig | None = None, **kwargs: Any) -> SwarmParallelEnv:
    """The native parallel environment: ``parallel_env(world=..., max_steps=...)``, ``parallel_env(cfg)``."""
    return SwarmParallelEnv(config, **kwargs)


def raw_env(config: EnvConfig | None = None, **kwargs: Any):
    """The AEC form without wrappers (PettingZoo's ``parallel_to_aec`` conversion)."""
    return parallel_to_aec_wrapper(SwarmParallelEnv(config, **kwargs))


def env(config: EnvConfig | None = None, **kwargs: Any):
    """The AEC form with PettingZoo's usual wrappers (bounds check, order enforcement)."""
    aec = raw_env(config, **kwargs)
    aec = wrappers.AssertOutOfBoundsWrapper(aec)
    return wrappers.OrderEnforcingWrapper(aec)
