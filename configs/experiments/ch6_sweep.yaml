name: ch6_sweep
description: >-
  Thesis chapter 6 parameter analysis. The top level is the grid of Tables 6.6-6.9
  (penaltyFactor x W_target x W_flock, random and sorted order, worlds 6.1 and 6.2), run with
  the thesis' straight-line target distance and with the geodesic one (the faithful variant
  rarely solves the rebuilt maze-like group worlds, so its KPIs would be empty); `variants`
  are the other chapter 6 tables as sweeps of the same schema (fields left out are taken from
  the top level): target_threshold (Tables 6.10, 6.11), with and without the wait move
  (Tables 6.14-6.16) and, beyond the thesis, euclidean against geodesic target distance.
  KPIs of section 6.3.1 are computed from the medians over the successful seeds.
  Run with: python benchmarks/ch6_sweep.py
seeds: {start: 0, count: 5}
max_steps: 1000
env:
  connectivity: 8
  corner_cutting: false
worlds:
  - {name: "6.1 group", world: group-6-1}
  - {name: "6.2 group", world: group-6-2}
policy: bioib
base:
  options: {}
grid:
  target_metric: [euclidean, geodesic]
  order: [random, sorted]
  penalty_factor: [5, 10, 25]
  w_target: [0.5, 1.0, 2.5]
  w_flock: [1, 2, 5]
variants:
  - name: target_threshold (Tables 6.10, 6.11)
    # The thesis' own motion model (its BIOiB filter does not test corners): with the env's
    # default no-corner-cutting rule the straight-line variant solves too few of these worlds.
    env: {connectivity: 8, corner_cutting: true}
    seeds: {start: 0, count: 10}
    worlds:
      - {name: "2.1 thesis 10x20 N=4", world: thesis-10x20-n4}
    grid:
      order: [random, sorted]
      target_threshold: [2, 5, 10]
      penalty_factor: [5, 10, 25]
      w_target: [0.5, 1.0, 2.5]
      w_flock: [1, 2, 5]
  - name: wait move (Tables 6.14-6.16)
    worlds:
      - {name: "6.1 group", world: group-6-1}
    grid:
      target_metric: [euclidean, geodesic]
      allow_wait: [true, false]
      penalty_factor: [5, 10, 25]
      w_target: [0.5, 1.0, 2.5]
      w_flock: [1, 2, 5]
  - name: order and wait at the Table 6.14 setting
    seeds: {start: 0, count: 20}
    worlds:
      - {name: "6.1 group", world: group-6-1}
      - {name: "6.3 group", world: group-6-3}
      - {name: "2.1 thesis 10x20 N=4", world: thesis-10x20-n4}
    base:
      options: {penalty_factor: 25, w_target: 2.5, w_flock: 2}
    grid:
      target_metric: [euclidean, geodesic]
      order: [random, sorted]
      allow_wait: [true, false]
  - name: euclidean vs geodesic (beyond the thesis)
    seeds: {start: 0, count: 20}
    worlds:
      - {name: "2.1 thesis 10x20 N=4", world: thesis-10x20-n4}
      - {name: "2.3 thesis 10x20 N=7", world: thesis-10x20-n7}
      - {name: "6.1 group", world: group-6-1}
      - {name: "6.4 group", world: group-6-4}
    grid:
      target_metric: [euclidean, geodesic]
