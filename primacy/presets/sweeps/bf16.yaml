description: "bf16 parity - MBPO learning with agent and model matmuls in fp32 and in bf16 (not in the paper; the check for precision=auto)"
seeds: [0, 1, 2, 3, 4]
tasks: [InvertedPendulum-v5, Hopper-v5]
groups:
  fp32:           # the CI overlay: 5k env steps, 5 x 3x128 model, SAC 2x64 at UTD 10
    algo: mbpo
    settings: [overlay=ci, agent.precision=fp32, model.precision=fp32]
  bf16:
    algo: mbpo
    settings: [overlay=ci, agent.precision=bf16, model.precision=bf16]
labels:           # how reports name each setting
  fp32: "MBPO, fp32"
  bf16: "MBPO, bf16"
smoke:
  seeds: [0]
  tasks: [InvertedPendulum-v5]
  settings: [overlay=tiny]
