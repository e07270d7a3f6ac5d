# Smoke-test sizes (seconds on a CPU): not for results.
total_steps: 600
warmup_steps: 200
agent:
  precision: fp32   # not auto: bf16 is slower at these sizes on a CPU
  hidden: [32, 32]
  utd: 2
eval:
  every: 200
  episodes: 2
reset:
  interval: 300
run:
  checkpoint_every: 300
  progress: false
