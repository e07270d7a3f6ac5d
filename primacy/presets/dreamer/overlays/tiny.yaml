# A tiny DreamerV2 for smoke runs and tests on 2 CPU cores (not a result): small networks, short sequences.
total_steps: 300
prefill: 60
pretrain: 2
batch_size: 4
batch_length: 10
model:
  deter: 32
  hidden: 32
  stoch: 8
  classes: 8
  depth: 8
  mlp_layers: 2
  mlp_units: 32
behaviour:
  horizon: 5
  layers: 2
  units: 32
replay:
  chunk: 64
eval:
  every: 100
  episodes: 1
