"""Held-out evaluation of any Policy on generator worlds ``spec.sample(seed)`` for small seeds.

Training draws its world seeds from ``[TRAIN_SEED_MIN, 2**63)``, so seeds below that are
never trained on; the same seeds give the same worlds to every policy being compared.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from baselines.policy import Policy, run_episode
from swarm_envs.config import EnvConfig
from swarm_envs.env import SwarmParallelEnv
from swarm_envs.worlds import parse_spec


def evaluate_policy(policy: Policy, world: str, seeds: range, env_config: EnvConfig) -> list[dict[str, Any]]:
    """One episode per seed; returns the run records (env metrics, policy stats, timings)."""
    from baselines.rl.vec_env import TRAIN_SEED_MIN

    if seeds and max(seeds) >= TRAIN_SEED_MIN:
        raise ValueError(f"evaluation seeds must stay below {TRAIN_SEED_MIN} (the training seed range)")
    spec = parse_spec(world)
    env = SwarmParallelEnv(env_config.replace(world=spec, render_mode=None))
    records = []
    for seed in seeds:
        result = run_episode(env, policy, seed=seed, options={"world": spec.sample(seed)})
        records.append(result.record())
    env.close()
    return records


def summarize(records: list[dict[str, Any]]) -> dict[str, float]:
    def mean(key: str) -> float:
        return float(np.mean([r[key] for r in records]))

    return {"episodes": len(records), "isr": mean("isr"), "success": mean("success"),
            "refusals": mean("refusals"), "makespan": mean("makespan")}


def evaluate_model(model_path: Path, cfg) -> dict[str, Any]:
    """The ``eval`` section of a TrainConfig for the model at ``model_path``, argmax and sampled actions.

    Both are reported because they differ a lot: a memoryless argmax policy repeats a refused
    move for as long as its observation stays the same, sampling breaks such standoffs.
    """
    from baselines.rl.policy import LearnedPolicy

    ev = cfg.eval
    env_config = cfg.env.replace(max_steps=ev.max_steps)
    seeds = range(ev.seed_start, ev.seed_start + ev.episodes)
    out: dict[str, Any] = {"eval_world": ev.world, "eval_seeds": [seeds[0], seeds[-1]]}
    for mode, deterministic in (("deterministic", True), ("sampled", False)):
        policy = LearnedPolicy.load(model_path, deterministic=deterministic)
        records = evaluate_policy(policy, ev.world, seeds, env_config)
        out[f"eval_{mode}"] = summarize(records)
    return out
