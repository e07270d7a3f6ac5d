# MBPO on InvertedPendulum-v5: the embedded quick task (not in the paper). Small budget;
# the paper's networks and UTDs otherwise. Use overlay=ci for a run of a few minutes.
env: InvertedPendulum-v5
total_steps: 15000
warmup_steps: 1000
rollout:
  min_length: 1
  max_length: 1
