description: "bf16 parity at the paper's SAC size - SAC alone (3x256 actor and critics) on Hopper in fp32 and in bf16 (not in the paper; the check for precision=auto at preset size)"
seeds: [0, 1, 2, 3, 4]
tasks: [Hopper-v5]
groups:
  fp32:           # the paper's SAC networks; UTD 4 and 8k env steps so that 10 runs fit on two CPU cores in ~35 minutes
    algo: sac
    settings: [agent.utd=4, warmup_steps=2000, total_steps=8000, eval.every=1000, agent.precision=fp32]
  bf16:
    algo: sac
    settings: [agent.utd=4, warmup_steps=2000, total_steps=8000, eval.every=1000, agent.precision=bf16]
labels:           # how reports name each setting
  fp32: "SAC, fp32"
  bf16: "SAC, bf16"
smoke:
  seeds: [0]
  settings: [overlay=tiny]
