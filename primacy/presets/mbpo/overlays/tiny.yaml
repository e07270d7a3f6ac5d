# Smoke-test sizes: seconds on one core. Learns nothing; exercises every code path.
total_steps: 600
warmup_steps: 200
max_episode_steps: 200
model:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  members: 3
  elites: 2
  hidden: [32, 32]
  batch_size: 64
  max_epochs: 3
  train_every: 100
rollout:
  batch: 200
  epoch_length: 100
  min_epoch: 2
  max_epoch: 4
  min_length: 1
  max_length: 3
agent:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  hidden: [32, 32]
  batch_size: 64
  utd: 1
eval:
  every: 100
  episodes: 2
run:
  checkpoint_every: 200
  progress: false
