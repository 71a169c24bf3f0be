name: ch4_controllers
description: >-
  Thesis chapter 4: planner + centralized controller, the three conflict strategies
  (4.1 waiting, 4.2 replanning, 4.3 bypassing) with Dijkstra and A* (a = 0.5), on the
  thesis' random worlds of section 2.2 (R = 10, C = 20, N = 4, 5, 7; a new world per seed),
  on the hand-made worlds rebuilt after 2.4, 2.5 and 3.3b (fixed worlds and a deterministic
  controller: every seed gives the same episode there) and on denser random worlds. KPIs of
  section 4.4: success rate, makespan, sum of costs, path length, waits, replans, deadlocks,
  planning seconds. Corners are not cut here (the env default): the hand-made worlds were
  rebuilt under that rule to reproduce chapter 4 (2.4: every strategy solves it, makespan 19
  as in Table 3.5; 2.5: waiting deadlocks head-on, replanning and bypassing solve it, Fig.
  4.4; 3.3b: waiting and replanning solve it, bypassing deadlocks, Figs. 4.2 and 4.5). With
  corner_cutting true, A* replanning also deadlocks in 3.3b. Robots stay on their goals
  (on_goal stay), the thesis' setting. 2400 episodes, under a minute on 2 cores.
  Run with: swarm-envs bench configs/experiments/ch4_controllers.yaml
  (or python benchmarks/ch4_controllers.py)
seeds: {start: 0, count: 50}
max_steps: 120
env:
  connectivity: 8
  corner_cutting: false
  on_goal: stay
worlds:
  - {name: "2.1 thesis N=4", world: "thesis:rows=10,cols=20,n_robots=4"}
  - {name: "2.2 thesis N=5", world: "thesis:rows=10,cols=20,n_robots=5"}
  - {name: "2.3 thesis N=7", world: "thesis:rows=10,cols=20,n_robots=7"}
  - {name: "2.4 crossing-flows", world: crossing-flows}
  - {name: "2.5 corridor-head-on", world: corridor-head-on}
  - {name: "3.3b narrow-passage", world: narrow-passage}
  - {name: "random 16x16 N=8 d=0.1", world: "random:rows=16,cols=16,n_robots=8,density=0.1"}
  - {name: "random 16x16 N=20 d=0.1", world: "random:rows=16,cols=16,n_robots=20,density=0.1"}
policies:
  - {name: Dijkstra wait, policy: planner, options: {planner: dijkstra, strategy: wait}}
  - {name: Dijkstra replan, policy: planner, options: {planner: dijkstra, strategy: replan}}
  - {name: Dijkstra bypass, policy: planner, options: {planner: dijkstra, strategy: bypass}}
  - {name: A* wait, policy: planner, options: {planner: astar, strategy: wait, a: 0.5}}
  - {name: A* replan, policy: planner, options: {planner: astar, strategy: replan, a: 0.5}}
  - {name: A* bypass, policy: planner, options: {planner: astar, strategy: bypass, a: 0.5}}
