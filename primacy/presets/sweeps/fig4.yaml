description: "Fig. 4 - MBPO at 10x dUTD from a random buffer vs one pre-initialised by the saved 10x policy (Hopper)"
seeds: [0, 1, 2, 3, 4]
groups:
  random:         # MBPO at model UTD 10 x dUTD; its final policy.pt is the "saved policy"
    algo: mbpo
    tasks: [Hopper-v5]
    settings: [model.utd_mult=10]
  preinit:        # the same, with the warm-up steps taken by that saved policy (same seed)
    algo: mbpo
    tasks: [Hopper-v5]
    after: [random]
    settings: [model.utd_mult=10, "init.policy={sweep}/runs/random-{task}-s{seed}"]
labels:           # how reports name each setting (the paper's wording)
  random: "MBPO 10× dUTD, random warm-up"
  preinit: "MBPO 10× dUTD, warm-up by the saved policy"
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny]
