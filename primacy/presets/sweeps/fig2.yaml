description: "Fig. 2 - resetting the agent helps SAC at UTD 32 but not MBPO (Hopper, 5 seeds)"
seeds: [0, 1, 2, 3, 4]
groups:
  sac:            # presets/sac/hopper.yaml: agent UTD 32, 400k steps; reset every 1e5
    algo: sac
    tasks: [Hopper-v5]
    axes:
      reset.target: [none, agent]
  mbpo:           # agent UTD 32 instead of 20; agent reset every 2e4 (the paper's MBPO setting)
    algo: mbpo
    tasks: [Hopper-v5]
    settings: [agent.utd=32, reset.interval=20000]
    axes:
      reset.target: [none, agent]
labels:           # how reports name each setting (the paper's wording)
  sac: "SAC{reset.target}"
  mbpo: "MBPO{reset.target}"
  reset.target: {none: "", agent: " + agent reset"}
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny, reset.interval=300]   # resets happen within the 600 smoke steps
