# PPO with one network shared by all robots (every robot is one slot of baselines/rl/vec_env.py).
# Train: swarm-envs train configs/train/ppo_default.yaml [--out runs/ppo_default]
# models/ppo_default.zip was trained from this file (seed 0). Measured on a shared 2-core box:
# 1.0M robot-steps = 128-150 CPU-seconds (one torch thread); wall 4-11 min with 7 other jobs.
# The training ISR curve plateaus near 0.97 after ~250k steps (models/ppo_default.png).
name: ppo_default
seed: 0
# MaskablePPO (sb3-contrib) masks wall/obstacle/corner moves from infos[agent]["action_mask"].
# Against plain PPO, same config: training ISR 0.38 vs 0.17 at 100k steps, >= 0.9 first at 180k
# vs 197k; held-out ISR (sampled actions) 0.9725 vs 0.960 -- a small edge, so it is kept.
algorithm: maskable_ppo
total_timesteps: 1000000
# Two torch threads made training 7x slower than one on this shared 2-core CPU.
torch_threads: 1
env:
  max_steps: 64
  obs_radius: 5
  connectivity: 8
  on_goal: stay
  # The env's defaults plus potential shaping (0.1 per unit of shortest-path distance gained):
  # training ISR first reaches 0.9 at 180k steps with it, at 344k without (0.0 at 150k). Refused
  # -0.2 with gamma 0.99 was no better (2M steps, held-out ISR 0.960 sampled).
  rewards: {step: -0.01, arrival: 1.0, leave_goal: -1.0, refused: -0.1, progress: 0.1, success: 0.0}
worlds:
  # 14 x 8 + 4 x 4 = 128 slots; every reset draws a new world (seeds from [2**32, 2**63)).
  - {world: "random:rows=16,cols=16,n_robots=8,density=0.2", envs: 14}
  - {world: "thesis:rows=10,cols=20,n_robots=4", envs: 4}
ppo:
  n_steps: 64          # = max_steps: one rollout is one episode per copy (8192 transitions)
  batch_size: 2048
  n_epochs: 4
  learning_rate: 0.0003
  gamma: 0.97
  gae_lambda: 0.95
  clip_range: 0.2
  # ent_coef 0.002 and 0.0 gave the same held-out ISR (0.965) and did not cure argmax deadlocks.
  ent_coef: 0.01
network: {pi: [256, 256], vf: [256, 256], activation: tanh}
# Held-out check after training (eval.json, argmax and sampled actions): seeds 0..99 are
# never drawn in training.
eval:
  world: "random:rows=16,cols=16,n_robots=8,density=0.2"
  seed_start: 0
  episodes: 100
  max_steps: 64
