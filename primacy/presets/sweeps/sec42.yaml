description: "Sec. 4.2 - model error of MBPO at 10x dUTD with and without model reset, also on a reserved 1M-step SAC buffer (4 tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
groups:
  reserved:       # one SAC run per task at UTD 1 for 1M steps keeps its final buffer (replay.npz)
    algo: sac
    seeds: [0]
    settings: [overlay=reserved]
  mbpo:           # the 10x dUTD runs of the paper's comparison (Sec. 4.1 reset: all members, last 2 layers, 2e4)
    after: [reserved]
    settings: [model.utd_mult=10, "diag.reserved_buffer={sweep}/runs/reserved-{task}-s0"]
    axes:
      reset.target: [none, model]
labels:           # how reports name each setting (the paper's wording)
  reserved: "SAC, 1M steps (reserved buffer)"
  mbpo: "MBPO 10× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny, reset.interval=300]
  groups:
    reserved: [total_steps=400]
