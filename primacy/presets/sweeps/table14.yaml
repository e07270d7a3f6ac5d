description: "Table 14 - reset interval 1e4/2e4/5e4 at model UTD 1/2/5/10 x dUTD (4 tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
groups:
  no_reset:
    settings: [reset.target=none]
    axes:
      model.utd_mult: [1, 2, 5, 10]
  reset:
    settings: [reset.target=model]
    axes:
      model.utd_mult: [1, 2, 5, 10]
      reset.interval: [10000, 20000, 50000]
labels:           # how reports name each setting (the paper's wording)
  no_reset: "MBPO {model.utd_mult}× dUTD"
  reset: "MBPO {model.utd_mult}× dUTD + reset every {reset.interval}"
  reset.interval: {10000: "1e4", 20000: "2e4", 50000: "5e4"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  axes:
    model.utd_mult: [1, 10]
    reset.interval: [100, 300]
