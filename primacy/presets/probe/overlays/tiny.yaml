# Smoke-test sizes: seconds on one core. Exercises every code path; measures nothing.
total_steps: 400
warmup_steps: 100
model:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  members: 3
  elites: 2
  hidden: [32, 32]
  batch_size: 64
  max_epochs: 3
  train_every: 100
diag:
  every: 100
  window: 50
  batch: 100
reset:
  interval: 200
run:
  checkpoint_every: 200
  progress: false
