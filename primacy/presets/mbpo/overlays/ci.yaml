# CI learning test and `make demo` on InvertedPendulum-v5: small networks and budgets that
# learn in under two minutes on one CPU core. Not the paper's settings (those are the env
# presets): smaller model and agent, 5k rollouts per event, agent UTD 5 at learning rate
# 1e-3 (instead of 20 at 3e-4), initial temperature 0.1 (instead of 1.0) so the 1-D task is
# not dominated by the entropy bonus early on, one torch thread.
# Seen (AMD EPYC Zen 3, 2 cores): with reset, seeds 0/1/2 reach 1000 at env step
# 3000/3500/3000; `make demo` trained in 1:42 with the hand-written SAC gradients (2:03 at two
# threads; UTD 10 at 3e-4 reached 1000 at 3000/3500 too, in 3:03), and trains in 2:00-2:16 with
# the losses differentiated by autograd (1:45-1:56 for the old code, run alternately).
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
  utd: 5
  lr: 1.0e-3
  init_alpha: 0.1
eval:
  every: 500
  episodes: 3
reset:
  interval: 1000
run:
  checkpoint_every: 0
  progress: false
  threads: 1   # small networks: a second thread only adds synchronisation (make demo: 1:42 at 1, 2:03 at 2)
