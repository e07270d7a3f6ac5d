description: "Table 12 - which layers to reset (first 2, last 2, random 2) at model UTD 10 x dUTD (4 tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
settings: [model.utd_mult=10]
groups:
  no_reset:
    settings: [reset.target=none]
  reset:
    settings: [reset.target=model]
    axes:
      reset.layers: ["first:2", "last:2", "random:2"]
labels:           # how reports name each setting (the paper's wording)
  no_reset: "MBPO 10× dUTD"
  reset: "MBPO 10× dUTD + reset ({reset.layers})"
  reset.layers: {"first:2": "first 2 layers", "last:2": "last 2 layers", "random:2": "random 2 layers"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny, reset.interval=300]   # resets happen within the 600 smoke steps
