env: Walker2d-v5
seed: 0
seeds: []
device: auto
total_steps: 14000
stream: /work/main/results/premise-walker/runs/stream-Walker2d-v5-s0
stride: 4
warmup_steps: 2500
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
  utd_mult: 1.0
  utd_rule: interval
reset:
  layers: last:2
  members: all
  alpha: 1.0
  optimizer: auto
  init: own
  target: model
  interval: 3500
diag:
  batch: 1000
  plasticity: true
  dormant_threshold: 0.025
  every: 250
  window: 1000
  reserved_buffer: ''
  reserved_last: 0
refit:
  at: []
  patience: 20
  max_updates: 20000
run:
  dir: /work/main/results/premise-walker/runs/early_reset-Walker2d-v5-model.utd_mult=1-s0
  checkpoint_every: 10000
  threads: 1
  progress: false
  tensorboard: true
