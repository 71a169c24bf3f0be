# Tiny experiment for the CLI tests: 2 worlds x 2 policies x 3 seeds, a few steps each.
name: tiny
description: "Random policies on two tiny worlds."
seeds: {start: 0, count: 3}
max_steps: 12
env: {connectivity: 8}
worlds:
  - {name: corridor, world: corridor.yaml}
  - {name: rand6, world: "random:rows=6,cols=6,n_robots=3,density=0.1"}
policies:
  - {name: random, policy: random}
  - {name: random-unmasked, policy: random, options: {masked: false}}
