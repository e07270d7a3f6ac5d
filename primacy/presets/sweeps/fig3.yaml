description: "Fig. 3 - MBPO on Hopper: model UTD 1/2/5/10 x dUTD (left), agent UTD 1..80 (right)"
seeds: [0, 1, 2, 3, 4]
groups:
  model_utd:
    algo: mbpo
    tasks: [Hopper-v5]
    axes:
      model.utd_mult: [1, 2, 5, 10]
  agent_utd:
    algo: mbpo
    tasks: [Hopper-v5]
    axes:
      agent.utd: [1, 5, 10, 20, 40, 80]
labels:           # how reports name each setting (the paper's wording)
  model_utd: "MBPO {model.utd_mult}× dUTD"
  agent_utd: "MBPO, agent UTD {agent.utd}"
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny]
  axes:
    model.utd_mult: [1, 10]
    agent.utd: [1, 5]
