env: Hopper-v5
seed: 1
seeds: []
device: auto
total_steps: 200000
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
  every: 5000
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
  dir: /work/main/results/premise-reserved/runs/reserved-Hopper-v5-s1
  checkpoint_every: 10000
  threads: 1
  progress: false
  tensorboard: true
