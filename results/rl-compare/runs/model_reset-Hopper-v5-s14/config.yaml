env: Hopper-v5
seed: 14
seeds: []
device: auto
total_steps: 8000
warmup_steps: 1000
max_episode_steps: 1000
cuda_graphs: false
real_ratio: 0.05
termination: auto
term:
  hidden:
  - 200
  - 200
  inputs: next_obs
  lr: 0.001
  batch_size: 256
  updates: 200
  threshold: 0.5
  prior_correction: 0.5
model:
  members: 5
  elites: 3
  hidden:
  - 128
  - 128
  - 128
  act: relu
  init: trunc_normal
  lr: 0.001
  weight_decay:
  - 2.5e-05
  - 5.0e-05
  - 7.5e-05
  - 7.5e-05
  - 0.0001
  decay_form: half
  batch_size: 256
  holdout_ratio: 0.2
  holdout_cap: 5000
  patience: 5
  improvement: 0.01
  max_epochs: 0
  max_updates: 0
  early_stopping: true
  bootstrap: true
  shared_batches: false
  score_before: false
  logvar_max_init: 0.5
  logvar_min_init: -10.0
  logvar_bound_coef: 0.01
  precision: fp32
  train_every: 250
  utd_mult: 10.0
  utd_rule: interval
rollout:
  batch: 10000
  every: 250
  coupled: true
  min_epoch: 20
  max_epoch: 100
  min_length: 1
  max_length: 15
  epoch_length: 1000
  retain_epochs: 1
  batch_per_epoch: false
agent:
  hidden:
  - 128
  - 128
  act: relu
  lr: 0.0003
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  utd: 5
  target_entropy: null
  init_alpha: 1.0
  precision: fp32
  backprop: fused
reset:
  agent_parts: all
  layers: last:2
  members: all
  alpha: 1.0
  optimizer: auto
  init: own
  target: model
  interval: 1500
eval:
  every: 500
  episodes: 5
  before_reset: true
diag:
  batch: 1000
  plasticity: true
  dormant_threshold: 0.025
  model_error: true
  reserved_buffer: ''
  reserved_last: 0
replay:
  save: false
init:
  policy: ''
  steps: 0
  deterministic: false
run:
  dir: /work/main/results/rl-compare/runs/model_reset-Hopper-v5-s14
  checkpoint_every: 500
  threads: 1
  progress: false
  tensorboard: true
autombpo:
  controller: ''
  interval: 125
  epsilon: 0.0
  sample: true
  max_utd: 20
  start_utd: 10
  max_length: 0
  q_batch: 100000
  shift_window: 5000
  scales:
    model_loss: 0.01
    q_loss: 100.0
    policy_shift: 10.0
