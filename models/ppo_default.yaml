name: ppo_default
seed: 0
algorithm: maskable_ppo
total_timesteps: 1000000
torch_threads: 1
env:
  max_steps: 64
  obs_radius: 5
  connectivity: 8
  corner_cutting: false
  on_goal: stay
  rewards:
    step: -0.01
    arrival: 1.0
    leave_goal: -1.0
    refused: -0.1
    progress: 0.1
    success: 0.0
worlds:
- world: random:rows=16,cols=16,n_robots=8,density=0.2
  envs: 14
- world: thesis:rows=10,cols=20,n_robots=4
  envs: 4
ppo:
  n_steps: 64
  batch_size: 2048
  n_epochs: 4
  learning_rate: 0.0003
  final_learning_rate: null
  gamma: 0.97
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
network:
  pi:
  - 256
  - 256
  vf:
  - 256
  - 256
  activation: tanh
eval:
  world: random:rows=16,cols=16,n_robots=8,density=0.2
  seed_start: 0
  episodes: 100
  max_steps: 64
