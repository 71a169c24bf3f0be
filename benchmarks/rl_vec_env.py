"""Steps per second (robot-steps) of the training adapters: SuperSuit's vector env vs SwarmVecEnv.

Both run the same env (on_goal="stay", a new random world per reset) with random actions in one
process, interleaved in rounds so that load from other processes hits both alike.
Run: python benchmarks/rl_vec_env.py [--copies 16] [--steps 400] [--rounds 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def supersuit_env(spec: str, copies: int, max_steps: int):
    import supersuit as ss

    import swarm_envs

    env = swarm_envs.parallel_env(world=spec, max_steps=max_steps)
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    return ss.concat_vec_envs_v1(vec, copies, num_cpus=0, base_class="stable_baselines3")


def own_env(spec: str, copies: int, max_steps: int):
    from baselines.rl.vec_env import SwarmVecEnv
    from swarm_envs.config import EnvConfig

    return SwarmVecEnv(EnvConfig(max_steps=max_steps), [(spec, copies)], seed=0)


def rate(vec, steps: int, rng: np.random.Generator) -> float:
    vec.reset()
    n_actions = vec.action_space.n
    actions = rng.integers(n_actions, size=(steps, vec.num_envs))
    t0 = time.perf_counter()
    for t in range(steps):
        vec.step(actions[t])
    return steps * vec.num_envs / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", default="random:rows=16,cols=16,n_robots=8,density=0.2")
    parser.add_argument("--copies", type=int, default=16)
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--max-steps", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    envs = {"supersuit": supersuit_env(args.spec, args.copies, args.max_steps),
            "SwarmVecEnv": own_env(args.spec, args.copies, args.max_steps)}
    rng = np.random.default_rng(0)
    results: dict[str, list[float]] = {k: [] for k in envs}
    for _ in range(args.rounds):
        for name, vec in envs.items():
            results[name].append(rate(vec, args.steps, rng))
    base = np.median(results["supersuit"])
    for name, rates in results.items():
        med = float(np.median(rates))
        print(f"{name:12s} {med:10.0f} robot-steps/s  (x{med / base:.2f} of supersuit; rounds {rates})")


if __name__ == "__main__":
    main()
