"""Single-robot graph search on the grid (thesis chapter 3)."""

from swarm_envs.planning.components import connected_components
from swarm_envs.planning.distance import distance_map, distance_maps
from swarm_envs.planning.grid import GridGraph
from swarm_envs.planning.search import (
    HEURISTICS,
    PLANNERS,
    SearchResult,
    astar,
    bidirectional_astar,
    dijkstra,
    plan,
)

__all__ = [
    "HEURISTICS",
    "PLANNERS",
    "GridGraph",
    "SearchResult",
    "astar",
    "bidirectional_astar",
    "connected_components",
    "dijkstra",
    "distance_map",
    "distance_maps",
    "plan",
]
