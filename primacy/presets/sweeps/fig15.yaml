description: "Fig. 15 - AutoMBPO against MBPO with model reset at 10x model UTD (4 MuJoCo tasks)"
seeds: [0, 1, 2, 3, 4]
tasks: [Hopper-v5, Walker2d-v5, HalfCheetah-v5, Humanoid-v5]
groups:
  baseline:       # vanilla MBPO at 10x dUTD: the curve AutoMBPO's reward is measured against
    algo: mbpo
    seeds: [0]
    settings: [model.utd_mult=10]
  controller:     # AutoMBPO controller training (10 stages x 10 shortened runs per task; ~55x one run)
    algo: autombpo
    seeds: [0]
    after: [baseline]
    settings: ["baseline={sweep}/runs/baseline-{task}-s0"]
  autombpo:       # fresh full-length MBPO runs at 10x driven by the trained controller (sampled actions)
    algo: mbpo
    after: [controller]
    settings: [model.utd_mult=10, "autombpo.controller={sweep}/runs/controller-{task}-s0"]
  reset:          # the Sec. 4.1 model reset: all members, last 2 hidden layers, every 2e4 steps
    algo: mbpo
    settings: [model.utd_mult=10, reset.target=model]
labels:           # how reports name each setting (the paper's wording)
  baseline: "MBPO 10× dUTD"
  controller: "AutoMBPO controller training"
  autombpo: "AutoMBPO"
  reset: "MBPO 10× dUTD + reset"
smoke:
  seeds: [0]      # one seed and one run per controller stage: the whole chain, in about a minute on 2 cores
  tasks: [Hopper-v5]
  settings: [overlay=tiny]
  groups:
    controller: [runs=1]
    reset: [reset.interval=300]
