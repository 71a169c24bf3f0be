# Tiny sweep for the CLI tests: BIOiB on one small world, a 2 x 2 grid, 2 seeds.
name: tiny-sweep
seeds: {start: 0, count: 2}
max_steps: 40
worlds:
  - {name: open, world: open.yaml}
policy: bioib
base: {w_target: 0.5}
grid:
  penalty_factor: [5, 10]
  w_flock: [1.0, 2.0]
variants:
  - name: sorted order
    seeds: [0]
    base: {options: {w_target: 1.0, order: sorted}}
    grid:
      allow_wait: [true, false]
