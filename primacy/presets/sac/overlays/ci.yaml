# CI learning test on InvertedPendulum-v5 (one CPU core, about two minutes): small agent,
# UTD 8, initial temperature 0.1 (instead of 1.0) so the 1-D task is not dominated by the
# entropy bonus early on. Not the paper's settings. Seen: seeds 1 and 2 reach 1000 by env
# step 3000 and 4000; seed 0 learns later (after 4500).
total_steps: 5000
warmup_steps: 1000
agent:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  hidden: [64, 64]
  utd: 8
  init_alpha: 0.1
eval:
  every: 500
  episodes: 3
run:
  checkpoint_every: 0
  progress: false
