# BIOiB with the thesis' basic parameter setting (Table 5.1). Load with
# BIOiBParams.from_yaml(path) or BIOiB(**options); any option left out keeps its default.
name: bioib-default
policy: bioib
description: >-
  The fish-school swarm policy of thesis chapter 5 (Algorithm 5) as published: random
  processing order, nine candidate moves including waiting, straight-line distance to the goal.
options:
  max_iter: 10000          # maxIter; the harness's max_steps ends episodes earlier
  target_threshold: 10     # targetThreshold: inside it a robot ignores the swarm centre
  penalty_factor: 5        # penaltyFactor: added to moves that do not approach the goal
  stuck_threshold: 5       # stuckThreshold: repeated iterations before a random impulse
  wait_threshold: 30       # waitThreshold: distance from the centre that makes the swarm wait
  w_target: 0.5            # W_target,initial
  w_flock: 1.0             # W_flock,initial
  history_length: 4        # not in the thesis: cells remembered for stuck detection
  order: random            # "random" (section 5.3.3.3) or "sorted" (section 6.2)
  allow_wait: true         # false: the 8-direction modification of section 6.5
  target_metric: euclidean # "geodesic": shortest-path distance (beyond the thesis)
  route_around_parked: true  # geodesic only: robots parked on their goals count as walls
