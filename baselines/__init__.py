"""Policies that act through the swarm environment's step API, and the harness around them."""

from baselines.policy import EpisodeResult, Policy, RandomPolicy, run_episode

__all__ = ["EpisodeResult", "Policy", "RandomPolicy", "run_episode"]
