"""Learned policies: PPO with one network shared by all robots (the ``rl`` extra).

Importing this package is cheap and torch-free; torch and stable-baselines3 load when a
model is trained or loaded (``LearnedPolicy``, ``train``, ``SwarmVecEnv``).
"""

from __future__ import annotations

from typing import Any

from baselines.rl.config import TrainConfig

__all__ = ["LearnedPolicy", "SwarmVecEnv", "TrainConfig", "train"]


def __getattr__(name: str) -> Any:
    if name == "LearnedPolicy":
        from baselines.rl.policy import LearnedPolicy

        return LearnedPolicy
    if name == "SwarmVecEnv":
        from baselines.rl.vec_env import SwarmVecEnv

        return SwarmVecEnv
    if name == "train":
        from baselines.rl.train import train

        return train
    raise AttributeError(f"module 'baselines.rl' has no attribute {name!r}")
