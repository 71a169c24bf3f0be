name: thesis-10x20-n7
description: >-
  The thesis' random world generator at the size of its example worlds: starts in the first
  column, goals in the last, obstacle draws from eq. 2.1 between them (see
  swarm_envs.worlds.generators for the reading of the formula). No seed: a new world is
  drawn from every reset seed.
thesis: "Section 2.2, eq. 2.1; Fig. 2.3: R = 10, C = 20, N = 7"
generator: thesis
rows: 10
cols: 20
n_robots: 7
