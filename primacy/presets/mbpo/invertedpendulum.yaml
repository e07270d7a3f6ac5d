# MBPO on InvertedPendulum-v5: the embedded quick task (not in the paper). The default budget
# (15k steps), a 1k warm-up and rollout length 1; the paper's networks and UTDs otherwise.
# Use overlay=ci for a run of a few minutes.
warmup_steps: 1000
rollout:
  max_length: 1
