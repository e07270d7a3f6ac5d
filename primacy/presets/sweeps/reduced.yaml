description: "Reduced RL comparison - MBPO at 10x dUTD with small networks on Hopper (8k steps): no reset, the world model reset, the agent reset; 5 seeds (reduced scale: about 15 min a run on one core, 15 runs)"
seeds: [0, 1, 2, 3, 4]
tasks: [Hopper-v5]
groups:
  mbpo:
    # Reduced from the paper's Hopper setting (Table 9: 130k steps, 7 x 4x400 model, 3x256 SAC at agent UTD
    # 20, a reset every 2e4) so that the 15 runs fit about 4 core-hours (one session on 2 cores): the probe's
    # 5 x 3x128 model (it showed the bias there), 2x128 SAC at agent UTD 5, 8k steps with a 1k-step random
    # warm-up (paper: 5k), 10k start states per rollout (at 10x dUTD one every 25 steps: the paper's 100k per
    # 250 steps), a reset every 1,500 of the 7k learning steps (paper: every 2e4 of 125k, about 6 resets; the
    # agent reset at the same interval as the model's, as the paper's Fig. 2 MBPO setting does).
    settings: [total_steps=8000, warmup_steps=1000, model.utd_mult=10, model.members=5, model.elites=3,
               "model.hidden=[128,128,128]", model.precision=fp32, "agent.hidden=[128,128]", agent.utd=5,
               agent.precision=fp32, rollout.batch=10000, reset.interval=1500, eval.every=500, eval.episodes=5,
               run.checkpoint_every=500]
    axes:
      reset.target: [none, model, agent]
# Final return: the mean of the evaluations from 4,500 to 8,000 (the last 8 of 16, 5 episodes each). One
# evaluation of Hopper at this scale swings by hundreds between neighbours, so the score averages the second half.
score_last: 8
labels:           # how reports name each setting (the paper's wording)
  mbpo: "MBPO 10× dUTD{reset.target}"
  reset.target: {none: "", model: " + reset", agent: " + agent reset"}
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny, total_steps=600, warmup_steps=200, reset.interval=200, eval.every=200, eval.episodes=1]
