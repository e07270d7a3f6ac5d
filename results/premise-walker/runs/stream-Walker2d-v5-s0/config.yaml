env: Walker2d-v5
seed: 0
seeds: []
device: auto
total_steps: 60000
warmup_steps: 5000
max_episode_steps: 1000
cuda_graphs: false
agent:
  hidden:
  - 256
  - 256
  act: relu
  lr: 0.0003
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  utd: 1
  target_entropy: null
  init_alpha: 1.0
  precision: fp32
  backprop: fused
reset:
  agent_parts: all
  target: none
  interval: 100000
eval:
  every: 2000
  episodes: 3
  before_reset: true
diag:
  batch: 1000
  plasticity: true
  dormant_threshold: 0.025
replay:
  save: true
init:
  policy: ''
  steps: 0
  deterministic: false
run:
  dir: /work/main/results/premise-walker/runs/stream-Walker2d-v5-s0
  checkpoint_every: 5000
  threads: 1
  progress: false
  tensorboard: true
