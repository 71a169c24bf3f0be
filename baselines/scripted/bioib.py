"""BIOiB, the thesis' fish-school swarm policy (chapter 5, Algorithm 5; variants of sections 6.2, 6.5).

One ``act`` call is one BIOiB iteration and one environment step. The policy is swarm-level
(centralized in what it reads, local in how each robot decides), and reads from the
environment handed to ``reset``:

* ``env.world.obstacles`` with ``env.config.connectivity`` / ``env.config.corner_cutting``:
  the static move rules (through ``GridGraph.move_masks``, the same table the env checks);
* ``env.positions``, ``env.present`` every iteration and ``env.goals``;
* ``env.tables.distance_maps`` only with ``target_metric="geodesic"``;
* ``env.possible_agents`` for the agent names.

An iteration (section 5.3.3 / Algorithm 5):

1. Swarm centre = mean cell of the robots on the grid; the robot farthest from it. If it is
   farther than ``wait_threshold``, every other robot's flock attraction point becomes the
   *waiting point*, the midpoint between the centre and that robot (our reading of "compute
   waiting point near distant robot, move swarm towards this point"), while the distant robot
   keeps being pulled to the centre, so the gap closes from both sides.
2. Processing order: a fresh permutation (``order="random"``, section 5.3.3.3) or ascending
   distance to goal (``order="sorted"``, section 6.2; stable, so ties keep robot order).
3. Every robot not on its goal scores its candidate moves (all of them, vectorized over
   robots): ``w_target * cost_target + w_flock * cost_flock`` (the flock term only while the
   robot is farther than ``target_threshold`` from its goal), plus ``penalty_factor`` when
   the move does not bring it strictly closer to its goal. Ties are broken uniformly at
   random (the thesis describes the direction choice as random with a bias to the goal,
   appendix A). Then, in processing order, each robot takes its cheapest *valid* candidate:
   inside the grid, not an obstacle, no corner cut (unless allowed), not a cell a robot holds
   or has claimed this iteration, and not a diagonal crossing a move already claimed. A
   robot's current cell is held until it is processed, so swaps and cycles cannot arise and
   the environment refuses none of the proposed moves.
4. Stuck detection (section 5.3.3.4): each robot remembers the last ``history_length`` cells
   it occupied. A chosen cell that is already in that history (waiting, oscillating, circling)
   increments its stuck counter, any new cell resets it; at ``stuck_threshold`` the robot
   takes a uniformly random valid move instead (the random impulse) and the counter resets.

``history_length`` is not given by the thesis; the default 4 is the shortest history that
recognises every loop a robot can walk on its own in a grid (waiting, a 2-cell back-and-forth,
a 3-cell triangle and a 4-cell square), while a robot that keeps progressing never revisits a
cell in 4 steps and so is never flagged.

Variants: ``allow_wait=False`` drops the wait candidate (section 6.5, 8 directions); a robot
then waits only when no move is valid. ``target_metric="geodesic"`` (beyond the thesis, its
chapter 7 list) replaces the straight-line distance to the goal by the shortest-path distance
from the goal's distance map, in the cost, the penalty test, the threshold and the sorted
order, so robots stop stalling behind concave obstacles; with ``route_around_parked`` (default)
a robot that stalls after some robot parked on its goal gets a map that treats the parked
robots as obstacles, since in "stay" mode they are walls the static maps lead others into.

Randomness is one ``numpy.random.default_rng(seed)`` stream per episode (order, ties,
impulses): the same seed gives the same actions bit for bit. ``max_iter`` caps the
iterations the policy moves in; after it, it proposes waits (the harness's ``max_steps``
normally ends the episode first).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarm_envs import actions as action_table
from swarm_envs.planning import GridGraph, distance_maps
from swarm_envs.yaml_io import read_yaml_mapping

ORDERS = ("random", "sorted")
TARGET_METRICS = ("euclidean", "geodesic")
_POLICY_FILE_KEYS = ("name", "description", "policy", "options")


@dataclass(frozen=True)
class BIOiBParams:
    """BIOiB parameters; defaults are thesis Table 5.1 plus the documented extras.

    ``max_iter`` 10000, ``target_threshold`` 10, ``penalty_factor`` 5, ``stuck_threshold`` 5,
    ``wait_threshold`` 30, ``w_target`` 0.5, ``w_flock`` 1.0 (Table 5.1); ``history_length``
    4 (see the module docstring), ``order`` "random", ``allow_wait`` True and
    ``target_metric`` "euclidean" reproduce the thesis' original algorithm.
    """

    max_iter: int = 10000
    target_threshold: float = 10.0
    penalty_factor: float = 5.0
    stuck_threshold: int = 5
    wait_threshold: float = 30.0
    w_target: float = 0.5
    w_flock: float = 1.0
    history_length: int = 4
    order: str = "random"
    allow_wait: bool = True
    target_metric: str = "euclidean"
    route_around_parked: bool = True

    def __post_init__(self) -> None:
        for name in ("max_iter", "stuck_threshold", "history_length"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"BIOiB option {name!r} must be an integer >= 1, got {value!r}")
            object.__setattr__(self, name, int(value))
        for name in ("target_threshold", "penalty_factor", "wait_threshold", "w_target", "w_flock"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ValueError(f"BIOiB option {name!r} must be a number >= 0, got {value!r}")
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"BIOiB option {name!r} must be a finite number >= 0, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.order not in ORDERS:
            raise ValueError(f"BIOiB option 'order' must be one of {ORDERS}, got {self.order!r}")
        if not isinstance(self.allow_wait, (bool, np.bool_)):
            raise ValueError(f"BIOiB option 'allow_wait' must be true or false, got {self.allow_wait!r}")
        object.__setattr__(self, "allow_wait", bool(self.allow_wait))
        if not isinstance(self.route_around_parked, (bool, np.bool_)):
            raise ValueError(f"BIOiB option 'route_around_parked' must be true or false, "
                             f"got {self.route_around_parked!r}")
        object.__setattr__(self, "route_around_parked", bool(self.route_around_parked))
        if self.target_metric not in TARGET_METRICS:
            raise ValueError(f"BIOiB option 'target_metric' must be one of {TARGET_METRICS}, "
                             f"got {self.target_metric!r}")

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str | None = None) -> BIOiBParams:
        """Parameters from a mapping; an unknown key or bad value names the field (and ``source``)."""
        prefix = f"{source}: " if source else ""
        if not isinstance(data, Mapping):
            raise ValueError(f"{prefix}BIOiB options must be a mapping, got {type(data).__name__}")
        known = cls.field_names()
        for key in data:
            if key not in known:
                raise ValueError(f"{prefix}unknown BIOiB option {key!r}; known: {', '.join(known)}")
        try:
            return cls(**dict(data))
        except ValueError as err:
            raise ValueError(f"{prefix}{err}") from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> BIOiBParams:
        """Load a policy file (``policy: bioib`` + ``options:``) or a flat mapping of options."""
        path = Path(path)
        data = read_yaml_mapping(path, ValueError, "a BIOiB options file")
        if "options" in data:
            extra = [k for k in data if k not in _POLICY_FILE_KEYS]
            if extra:
                raise ValueError(f"{path}: unknown key {extra[0]!r} in a policy file; "
                                 f"known: {', '.join(_POLICY_FILE_KEYS)}")
            if data.get("policy", "bioib") != "bioib":
                raise ValueError(f"{path}: field 'policy' is {data['policy']!r}, expected 'bioib'")
            data = data["options"] or {}
        return cls.from_dict(data, source=str(path))

    def replace(self, **changes: Any) -> BIOiBParams:
        return type(self).from_dict({**dataclasses.asdict(self), **changes})

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


class BIOiB:
    """The BIOiB swarm policy; ``BIOiB(params, **overrides)`` validates and raises ValueError.

    ``params`` is a BIOiBParams, a mapping of options or None (Table 5.1); keyword overrides
    win over it, so ``BIOiB(**yaml_options)`` works as well.
    """

    def __init__(self, params: BIOiBParams | Mapping[str, Any] | None = None, **overrides: Any) -> None:
        if params is None:
            params = BIOiBParams()
        elif isinstance(params, Mapping):
            params = BIOiBParams.from_dict(params)
        elif not isinstance(params, BIOiBParams):
            raise ValueError(f"BIOiB params must be a BIOiBParams or a mapping, got {type(params).__name__}")
        if overrides:
            params = params.replace(**overrides)
        self.params = params
        tags = [t for t, on in (("sorted", params.order == "sorted"), ("nowait", not params.allow_wait),
                                ("geodesic", params.target_metric == "geodesic")) if on]
        self.name = "-".join(["bioib", *tags])
        self._env = None
        self.last_order: list[int] = []
        self.last_flock_points: np.ndarray | None = None

    # -- episode -------------------------------------------------------------------------
    def reset(self, env: Any, seed: int | None = None) -> None:
        p = self.params
        self._env = env
        self._rng = np.random.default_rng(seed)
        conn = env.config.connectivity
        self._names = action_table.names(conn)
        self._deltas = np.asarray(action_table.deltas(conn), dtype=np.int64)
        world = env.world
        h, w = world.obstacles.shape
        self._shape = (h, w)
        grid = GridGraph(world.obstacles, connectivity=conn, corner_cutting=env.config.corner_cutting)
        masks = grid.move_masks()
        # static[r, c, k]: candidate k allowed from (r, c) by the grid alone; wait always is.
        self._static = np.concatenate([np.ones((h, w, 1), dtype=bool), masks], axis=2)
        self._goals = np.asarray(env.goals, dtype=np.int64)
        self._grid = grid
        self._static_dmaps = env.tables.distance_maps if p.target_metric == "geodesic" else None
        routed = self._static_dmaps is not None and p.route_around_parked
        # A private copy whose rows _update_maps replaces; the static maps stay untouched.
        self._dmaps = np.array(self._static_dmaps) if routed else self._static_dmaps
        self._parked_key = None
        self._parked_version = 0
        self._parked_grid = grid
        self._map_version = np.zeros(len(env.possible_agents), dtype=np.int64)
        self._agents = list(env.possible_agents)
        n = len(self._agents)
        self._first = 0 if p.allow_wait else 1  # candidates ranked: all, or without wait
        self._diag = [bool(dr != 0 and dc != 0) for dr, dc in self._deltas.tolist()]
        self._dlist = self._deltas.tolist()
        pos = np.asarray(env.positions, dtype=np.int64)
        flat = (pos[:, 0] * w + pos[:, 1]).tolist()
        self._history = [[c] for c in flat]
        self._stuck = [0] * n
        self._iterations = 0
        self._seconds = 0.0
        self._impulses = 0
        self._waits = 0
        self._forced_waits = 0
        self._far_iterations = 0
        self._direction_counts = np.zeros(len(self._names), dtype=np.int64)

    def _update_maps(self, pos: np.ndarray, parked: np.ndarray, active: np.ndarray) -> None:
        """Distance maps that treat robots parked on their goals as obstacles.

        A parked robot never moves again ("stay" mode), so for everyone else it is a wall; the
        static maps lead robots into it and they stall there like behind a concave obstacle.
        A robot's map is recomputed only once it has stalled (stuck counter > 0) and the parked
        set changed since its map was made: robots that keep progressing never pay for it, and
        the cost stays bounded with 500 robots. A robot cut off from its goal by parked robots
        keeps its static map (it can do no better than wait for a gap).
        """
        key = np.flatnonzero(parked).tobytes()
        if key != self._parked_key:
            self._parked_key = key
            self._parked_version += 1
            self._parked_grid = self._grid.with_blocked(pos[parked]) if parked.any() else self._grid
        need = active & (np.asarray(self._stuck) > 0) & (self._map_version < self._parked_version)
        idx = np.flatnonzero(need)
        if idx.size == 0:
            return
        self._map_version[idx] = self._parked_version
        if self._parked_grid is self._grid:
            self._dmaps[idx] = self._static_dmaps[idx]
            return
        fresh = distance_maps(self._parked_grid, self._goals[idx], dtype=np.float32)
        ok = np.isfinite(fresh[np.arange(idx.size), pos[idx, 0], pos[idx, 1]])
        self._dmaps[idx[ok]] = fresh[ok]
        self._dmaps[idx[~ok]] = self._static_dmaps[idx[~ok]]

    def _distances(self, cells: np.ndarray) -> np.ndarray:
        """Distance of candidate cells (N, K, 2) to each robot's goal, in the target metric.

        Out-of-grid candidates get inf; they are statically invalid and never chosen anyway.
        """
        h, w = self._shape
        r, c = cells[..., 0], cells[..., 1]
        inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
        if self._dmaps is None:
            g = self._goals[:, None, :]
            d = np.hypot(r - g[..., 0], c - g[..., 1])
        else:
            idx = np.arange(len(cells))[:, None]
            d = self._dmaps[idx, np.clip(r, 0, h - 1), np.clip(c, 0, w - 1)].astype(np.float64)
        return np.where(inside, d, np.inf)

    def act(self, observations: dict[str, np.ndarray], infos: dict[str, dict]) -> dict[str, int]:
        if self._env is None:
            raise RuntimeError("BIOiB.act called before reset(env, seed)")
        t0 = time.perf_counter()
        p = self.params
        env = self._env
        live = [a for a in self._agents if a in observations]
        if self._iterations >= p.max_iter or not np.any(env.present):
            return {a: 0 for a in live}
        self._iterations += 1
        pos = np.asarray(env.positions, dtype=np.int64)
        present = np.asarray(env.present, dtype=bool)
        n = len(pos)
        h, w = self._shape
        at_goal = (pos == self._goals).all(axis=1)
        active = present & ~at_goal

        if self._dmaps is not None and p.route_around_parked:
            self._update_maps(pos, present & at_goal, active)

        # 1. swarm centre, distant robot, waiting point
        on = pos[present].astype(np.float64)
        centre = on.mean(axis=0)
        flock_point = np.broadcast_to(centre, (n, 2)).copy()
        gap = np.hypot(pos[:, 0] - centre[0], pos[:, 1] - centre[1])
        gap[~present] = -1.0
        far = int(np.argmax(gap))
        if gap[far] > p.wait_threshold:
            self._far_iterations += 1
            flock_point[:] = 0.5 * (centre + pos[far])
            flock_point[far] = centre

        # 3a. vectorized scoring of every candidate of every robot
        cells = pos[:, None, :] + self._deltas[None, :, :]  # (N, K, 2)
        d_target = self._distances(cells)
        d_now = d_target[:, 0]
        d_flock = np.hypot(cells[..., 0] - flock_point[:, None, 0], cells[..., 1] - flock_point[:, None, 1])
        flocking = (d_now > p.target_threshold)[:, None]
        cost = p.w_target * d_target + np.where(flocking, p.w_flock * d_flock, 0.0)
        cost = cost + np.where(d_target >= d_now[:, None], p.penalty_factor, 0.0)
        static = self._static[pos[:, 0], pos[:, 1]]  # (N, K)
        cost = np.where(static, cost, np.inf)
        ranked = cost[:, self._first:]
        keys = self._rng.random(ranked.shape)
        ranking = (np.lexsort((keys, np.round(ranked, 9)), axis=-1) + self._first).tolist()
        static_l = static.tolist()
        cell_id = (np.clip(cells[..., 0], 0, h - 1) * w + np.clip(cells[..., 1], 0, w - 1)).tolist()

        # 2. processing order (after scoring, so the rng stream order is fixed)
        if p.order == "random":
            order = self._rng.permutation(n)
        else:
            order = np.argsort(d_now, kind="stable")
        order = [int(i) for i in order if active[i]]
        self.last_order = order  # diagnostics for tests and plots: who planned first
        self.last_flock_points = flock_point

        # 3b. sequential claim: held[cell] is the robot holding or having claimed a cell
        flat = (pos[:, 0] * w + pos[:, 1]).tolist()
        held = [-1] * (h * w)
        for i in np.flatnonzero(present).tolist():
            held[flat[i]] = i
        start_holder = list(held)
        target = list(flat)
        dlist, diag = self._dlist, self._diag

        def valid(i: int, k: int) -> bool:
            if k == 0:
                return True
            if not static_l[i][k]:
                return False
            cid = cell_id[i][k]
            if held[cid] != -1:
                return False
            if diag[k]:
                r, c = divmod(flat[i], w)
                dr, dc = dlist[k]
                side_a, side_b = r * w + c + dc, (r + dr) * w + c
                j = start_holder[side_a]
                if j >= 0 and target[j] == side_b:
                    return False
                j = start_holder[side_b]
                if j >= 0 and target[j] == side_a:
                    return False
            return True

        choice = [0] * n
        n_k = len(dlist)
        for i in order:
            best = 0
            for k in ranking[i]:
                if valid(i, k):
                    best = k
                    break
            else:
                self._forced_waits += 1
            cid = cell_id[i][best]
            hist = self._history[i]
            if cid in hist:
                self._stuck[i] += 1
            else:
                self._stuck[i] = 0
            if self._stuck[i] >= p.stuck_threshold:
                moves = [k for k in range(1, n_k) if valid(i, k)]
                if moves:
                    best = moves[int(self._rng.integers(len(moves)))]
                    cid = cell_id[i][best]
                    self._stuck[i] = 0
                    self._impulses += 1
            if best:
                held[flat[i]] = -1
                held[cid] = i
                target[i] = cid
            hist.append(cid)
            if len(hist) > p.history_length:
                del hist[0]
            choice[i] = best

        chosen = np.asarray(choice, dtype=np.int64)
        counts = np.bincount(chosen[active], minlength=n_k)
        self._direction_counts += counts
        self._waits += int(counts[0])
        self._seconds += time.perf_counter() - t0
        return {a: int(choice[i]) for i, a in enumerate(self._agents) if a in observations}

    def stats(self) -> dict[str, Any]:
        it = getattr(self, "_iterations", 0)
        secs = getattr(self, "_seconds", 0.0)
        names = getattr(self, "_names", action_table.names(8))
        counts = getattr(self, "_direction_counts", np.zeros(len(names), dtype=np.int64))
        return {
            "iterations": it,
            "seconds": secs,
            "seconds_per_iteration": secs / it if it else 0.0,
            "random_impulses": getattr(self, "_impulses", 0),
            "waits": getattr(self, "_waits", 0),
            "forced_waits": getattr(self, "_forced_waits", 0),
            "far_iterations": getattr(self, "_far_iterations", 0),
            "direction_counts": {name: int(c) for name, c in zip(names, counts, strict=True)},
        }
