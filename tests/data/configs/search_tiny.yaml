# Tiny graph-search experiment for the tests: 2 worlds x (3 planners + 3 weights on one world) x 3 seeds.
name: search_tiny
description: "Dijkstra, A* and bidirectional A* on two tiny worlds; weighted A* on the random one."
seeds: {start: 0, count: 3}
env: {connectivity: 8, corner_cutting: false}
worlds:
  - {name: corridor, world: corridor.yaml}
  - {name: rand8, world: "random:rows=8,cols=10,n_robots=3,density=0.2"}
search:
  planners:
    - {name: Dijkstra, planner: dijkstra, options: {queue: heap}}
    - {name: A* (array), planner: astar, options: {queue: array, heuristic: octile}}
    - {name: bidirectional A*, planner: bidirectional}
  weights:
    a: [0.0, 0.5, 1.0]
    worlds: [rand8]
    options: {queue: heap, heuristic: octile}
  repeats: 2
