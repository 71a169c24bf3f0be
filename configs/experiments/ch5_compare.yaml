name: ch5_compare
description: >-
  Thesis sections 5.5 and 6.1: planner + centralized controller with waiting (Dijkstra, A*)
  against BIOiB with its Table 5.1 parameters (and target_threshold = 2 as in Tables 5.5-5.7),
  computation time and iterations (Tables 5.2-5.7, 6.1-6.4), over many seeds instead of one.
  The thesis' 10 x 20 random worlds stand in for its worlds 5.2a-c (their sizes are not given);
  world 2.6 has no rebuilt counterpart, 3.3b (narrow-passage) is shown instead.
  The seed draws a new world for the generator worlds and a new BIOiB random stream for all;
  the planners are deterministic on the fixed worlds.
  corner_cutting is true: the thesis' BIOiB candidate filter and its planners do not test
  corners, and the group worlds 6.1-6.3 were rebuilt so that the faithful (straight-line)
  BIOiB solves them under that rule; with the env default (false) it stalls on them and the
  planners deadlock on 6.1. "BIOiB geodesic" (shortest-path target distance) is beyond the
  thesis. 1000 episodes, under a minute on 2 cores.
  Run with: swarm-envs bench configs/experiments/ch5_compare.yaml
  (or python benchmarks/ch5_bioib.py)
seeds: {start: 0, count: 20}
max_steps: 2000
env:
  connectivity: 8
  corner_cutting: true
worlds:
  - {name: "2.4 crossing-flows", world: crossing-flows}
  - {name: "2.5 corridor-head-on", world: corridor-head-on}
  - {name: "3.3b narrow-passage", world: narrow-passage}
  - {name: "2.1 thesis 10x20 N=4", world: thesis-10x20-n4}
  - {name: "2.2 thesis 10x20 N=5", world: thesis-10x20-n5}
  - {name: "2.3 thesis 10x20 N=7", world: thesis-10x20-n7}
  - {name: "6.1 group", world: group-6-1}
  - {name: "6.2 group", world: group-6-2}
  - {name: "6.3 group", world: group-6-3}
  - {name: "6.4 group", world: group-6-4}
policies:
  - {name: Dijkstra, policy: planner, options: {planner: dijkstra, strategy: wait}}
  - {name: A*, policy: planner, options: {planner: astar, strategy: wait}}
  - {name: BIOiB, policy: bioib, options: {}}
  - {name: "BIOiB tt=2", policy: bioib, options: {target_threshold: 2}}
  - {name: BIOiB geodesic, policy: bioib, options: {target_metric: geodesic}}
