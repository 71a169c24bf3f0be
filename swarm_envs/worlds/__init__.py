"""Worlds: the obstacle grid, robot starts and goals, their generators, loaders and checks."""

from swarm_envs.worlds.world import World, WorldError

__all__ = ["World", "WorldError"]
