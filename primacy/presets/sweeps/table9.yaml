description: "Table 9 - MBPO with and without model reset at model UTD 1/2/5/10 x dUTD (4 tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
groups:
  mbpo:
    axes:
      model.utd_mult: [1, 2, 5, 10]
      reset.target: [none, model]
labels:           # how reports name each setting (the paper's wording)
  mbpo: "MBPO {model.utd_mult}× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny, reset.interval=300]   # resets happen within the 600 smoke steps
  axes:
    model.utd_mult: [1, 10]
