# CI learning test on InvertedPendulum-v5: small networks and budgets that learn in a few
# minutes on one CPU core. Not the paper's settings (those are the env presets): smaller
# model and agent, 5k rollouts per event, agent UTD 10, initial temperature 0.1 (instead
# of 1.0) so the 1-D task is not dominated by the entropy bonus early on.
total_steps: 5000
warmup_steps: 500
model:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  members: 5
  elites: 3
  hidden: [128, 128, 128]
rollout:
  batch: 5000
  min_length: 1
  max_length: 1
agent:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU (make demo: 2:44 fp32, 3:40 bf16)
  hidden: [64, 64]
  utd: 10
  init_alpha: 0.1
eval:
  every: 500
  episodes: 3
reset:
  interval: 1000
run:
  checkpoint_every: 0
  progress: false
