"""Single-robot graph search on the grid (thesis chapter 3)."""

from swarm_envs.planning.components import connected_components
from swarm_envs.planning.grid import GridGraph

__all__ = ["GridGraph", "connected_components"]
