# Official DreamerV2's dmc_vision sizes instead of the paper's Table 8: RSSM deter and hidden 200, batch 16,
# learning rates 3e-4 / 8e-5 / 8e-5 (danijar/dreamerv2 configs.yaml, REFERENCE §3b).
batch_size: 16
model:
  deter: 200
  hidden: 200
  lr: 3.0e-4
behaviour:
  actor_lr: 8.0e-5
  critic_lr: 8.0e-5
