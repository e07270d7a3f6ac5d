# MBPO on InvertedPendulum-v5: the embedded quick task (not in the paper). Small budget;
# the paper's networks and UTDs otherwise. Use overlay=demo or overlay=ci for fast runs.
env: InvertedPendulum-v5
total_steps: 15000
warmup_steps: 1000
rollout:
  min_length: 1
  max_length: 1
