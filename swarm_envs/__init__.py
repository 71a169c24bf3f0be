"""swarm-envs: PettingZoo/Gymnasium grid worlds for swarm robot motion planning."""

__version__ = "0.1.0"
