description: "Issue 24 - MBPO at 10x dUTD with small networks on Hopper (15k steps): no reset, the world model reset, the agent reset; 5 seeds (reduced scale: about an hour a run on one core, 15 runs)"
seeds: [0, 1, 2, 3, 4]
tasks: [Hopper-v5]
groups:
  mbpo:
    # Reduced from the paper's Hopper setting (Table 9: 130k steps, 7 x 4x400 model, 3x256 SAC at agent UTD
    # 20, a reset every 2e4): the probe's 5 x 3x128 model (it showed the bias there), 2x128 SAC at agent UTD 10,
    # a 2k-step random warm-up (paper: 5k), 10k start states per rollout (at 10x dUTD one every 25 steps: the
    # paper's 100k per 250 steps), a reset every 2,500 of the 13k learning steps (paper: every 2e4 of 125k;
    # the agent reset at the same interval as the model's, as the paper's Fig. 2 MBPO setting does).
    settings: [total_steps=15000, warmup_steps=2000, model.utd_mult=10, model.members=5, model.elites=3,
               "model.hidden=[128,128,128]", model.precision=fp32, "agent.hidden=[128,128]", agent.utd=10,
               agent.precision=fp32, rollout.batch=10000, reset.interval=2500, eval.every=500, eval.episodes=5,
               run.checkpoint_every=500]
    axes:
      reset.target: [none, model, agent]
labels:           # how reports name each setting (the paper's wording)
  mbpo: "MBPO 10× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset", agent: " + agent reset"}
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny, total_steps=600, warmup_steps=200, reset.interval=200, eval.every=200, eval.episodes=1]
