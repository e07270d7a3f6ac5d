# CI learning test on InvertedPendulum-v5 (one CPU core, about a minute): small agent, UTD 4
# at learning rate 1e-3 (instead of 3e-4), initial temperature 0.1 (instead of 1.0) so the 1-D
# task is not dominated by the entropy bonus early on, one torch thread. Not the paper's
# settings. Seen (AMD EPYC Zen 3): seeds 0, 1, 2 reach 1000 by env step 3500, 4000, 4000 (58 s
# each, two runs side by side; UTD 8 at 3e-4 before: seeds 1 and 2 by 3000 and 4000).
total_steps: 5000
warmup_steps: 1000
agent:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  hidden: [64, 64]
  utd: 4
  lr: 1.0e-3
  init_alpha: 0.1
eval:
  every: 500
  episodes: 3
run:
  checkpoint_every: 0
  progress: false
  threads: 1   # small networks: a second thread only adds synchronisation
