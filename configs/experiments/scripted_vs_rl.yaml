name: scripted_vs_rl
description: >-
  The shipped PPO model (models/ppo_default.zip, trained with configs/train/ppo_default.yaml)
  against planner + centralized controller (A*, each conflict strategy) and BIOiB, on held-out
  worlds: training draws its world seeds from [2**32, 2**63), these seeds are 0..99. The random
  16 x 16 world at max_steps 64 is the issue's target setting; the thesis worlds were also in the
  training mix (other seeds). Run with: swarm-envs bench configs/experiments/scripted_vs_rl.yaml
seeds: {start: 0, count: 100}
max_steps: 64
env:
  connectivity: 8
  corner_cutting: false
  on_goal: stay
  obs_radius: 5       # the model's observation window; LearnedPolicy refuses any other
worlds:
  - {name: "random 16x16 d0.2 N=8", world: "random:rows=16,cols=16,n_robots=8,density=0.2"}
  - {name: "thesis 10x20 N=4", world: "thesis:rows=10,cols=20,n_robots=4"}
  - {name: "thesis 10x20 N=7", world: "thesis:rows=10,cols=20,n_robots=7"}
policies:
  - {name: "A* wait", policy: planner, options: {planner: astar, strategy: wait}}
  - {name: "A* replan", policy: planner, options: {planner: astar, strategy: replan}}
  - {name: "A* bypass", policy: planner, options: {planner: astar, strategy: bypass}}
  - {name: BIOiB, policy: bioib, options: {}}
  - {name: "BIOiB geodesic", policy: bioib, options: {target_metric: geodesic}}
  - {name: PPO, policy: ppo, options: {path: models/ppo_default.zip, deterministic: true}}
  - {name: "PPO sampled", policy: ppo, options: {path: models/ppo_default.zip, deterministic: false}}
  - {name: random, policy: random, options: {}}
