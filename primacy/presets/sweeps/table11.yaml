description: "Table 11 - ensemble size 1/3/5/7 with and without model reset, model UTD 10 x dUTD (4 tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [HalfCheetah-v5, Hopper-v5, Walker2d-v5, Humanoid-v5]
settings: [model.utd_mult=10]
groups:
  mbpo:
    axes:                          # elites = min(5, members), official MBPO's 5 of 7
      model.members+model.elites: [[1, 1], [3, 3], [5, 5], [7, 5]]
      reset.target: [none, model]
labels:           # how reports name each setting (the paper's wording)
  mbpo: "MBPO, {model.members+model.elites}{reset.target}"
  model.members+model.elites: {"1+1": "1 member", "3+3": "3 members", "5+5": "5 members", "7+5": "7 members (5 elites)"}
  reset.target: {none: "", model: " + reset"}
smoke:
  seeds: [0, 1]
  tasks: [Hopper-v5]
  settings: [overlay=tiny, reset.interval=300]   # resets happen within the 600 smoke steps
  axes:
    model.members+model.elites: [[1, 1], [3, 2]]
