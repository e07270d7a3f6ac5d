description: "Table 13 - how many members to reset (1/3/5/7) at model UTD 10 x dUTD (4 tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
settings: [model.utd_mult=10]
groups:
  no_reset:
    settings: [reset.target=none]
  reset:
    settings: [reset.target=model]
    axes:
      reset.members: [1, 3, 5, 7]
labels:           # how reports name each setting (the paper's wording)
  no_reset: "MBPO 10× dUTD"
  reset: "MBPO 10× dUTD + reset ({reset.members} of 7 members)"
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny, reset.interval=300]   # resets happen within the 600 smoke steps
  axes:
    reset.members: [1, 3]
