description: "The RL comparison, made informative: MBPO on Hopper (8k steps, small networks) at 1x and 10x dUTD without a reset, at 10x with the world model reset, and with the agent reset as the authors' code does it; 15 paired seeds for the model reset (the agent reset on 8); the evaluation of a reset step before the reset"
# Fixed before the runs:
# - why here: the model-only probe shows a next-window gap at 10x on this task (the reset 10x arm below the no-reset
#   one: -0.031 with fixed compute, 3 seeds, t test p = 0.25; -0.077 with MBPO's early stopping, the rule these runs
#   use, seed 0 of premise-rules) and none in the reset's favour at 1x (fixed compute +0.112, p = 0.01), so the 10x
#   model reset is where a return gain could show; the 1x no-reset arm is the premise in return.
# - scale: the reduced comparison's (reduced.yaml, which lists how it departs from the paper's Table 9): 8,000 steps
#   with 1,000 random ones, the probe's 5 x 3x128 model, SAC 2x128 at agent UTD 5, 10,000 start states a rollout, a
#   reset every 1,500 steps. Returns reach 150-350 there, where the paper's Hopper reaches 3,000: a test of the
#   early-training effect only.
# - the model reset: the paper's text (the last two hidden layers of every member, fresh Adam state; the default).
# - the agent reset: the authors' code (qzj-debug/reset_mbrl mbpo/trainer.py: Q1, Q2, their targets and the policy
#   re-drawn; the temperature and the optimizers kept: reset.agent_parts=networks), not the paper's text.
# - evaluation at a step with a reset and an evaluation: before the reset (eval.before_reset, the default, as the
#   authors' code does), so no scored evaluation measures a just re-drawn actor.
# - score: a run's mean return over its last 8 evaluations (4,500-8,000, 5 episodes each; two whole reset cycles).
# - test: paired over seeds (a seed fixes the warm-up data and the initial networks, so the arms of one seed share
#   their first 1,500 steps): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact
#   sign-flip p.
# - power, from the spread of the reduced sweep's paired differences (5 seeds, not kept: SD 83 for the model reset,
#   78 for the agent reset): 15 pairs detect 64 with 80% power at 5% (24% of that sweep's no-reset 272; the paper's
#   +19% at 10x, about 52 here, needs about 21 pairs); 8 pairs detect 90 for the agent reset (it was -131 there).
# - cost: at the reduced sweep's 18 min a 10x run (single-thread, two at a time, AMD EPYC 2 cores) and about 5 min a
#   1x run, about 12.5 core-hours; runs go seed by seed, so a sweep stopped part-way has every arm's first seeds.
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14]
tasks: [Hopper-v5]
settings: [total_steps=8000, warmup_steps=1000, model.members=5, model.elites=3, "model.hidden=[128,128,128]",
           model.precision=fp32, "agent.hidden=[128,128]", agent.utd=5, agent.precision=fp32, rollout.batch=10000,
           reset.interval=1500, eval.every=500, eval.episodes=5, run.checkpoint_every=500]
groups:
  none:           # no reset, at 1x and 10x dUTD (1x: one training every 250 steps; 10x: every 25)
    algo: mbpo
    axes:
      model.utd_mult: [1, 10]
  model_reset:    # the world model reset at 10x
    algo: mbpo
    settings: [model.utd_mult=10, reset.target=model]
  agent_reset:    # the agent reset at 10x, as the authors' code does it
    algo: mbpo
    seeds: [0, 1, 2, 3, 4, 5, 6, 7]
    settings: [model.utd_mult=10, reset.target=agent, reset.agent_parts=networks]
score_last: 8
plan:
  score: "a run's mean return over its last 8 evaluations (env steps 4,500-8,000, 5 episodes each: two whole reset cycles), each evaluation of a reset step taken before the reset."
  test: "paired over seeds (the same warm-up data and initial networks in each arm): the mean difference X - Y with a Student-t 95% interval, the t test's p and the exact sign-flip p."
  power: "from the reduced sweep's spread (SD of paired differences 83 for the model reset, 78 for the agent reset; 5 seeds): 15 pairs detect 64 with 80% power at 5% (24% of its no-reset 272; the paper's +19% needs about 21 pairs); 8 pairs detect 90 for the agent reset."
  compare:
    - ["MBPO 10× dUTD + reset", "MBPO 10× dUTD"]
    - ["MBPO 10× dUTD", "MBPO 1× dUTD"]
    - ["MBPO 10× dUTD + agent reset", "MBPO 10× dUTD"]
labels:
  none: "MBPO {model.utd_mult}× dUTD"
  model_reset: "MBPO 10× dUTD + reset"
  agent_reset: "MBPO 10× dUTD + agent reset"
smoke:
  seeds: [0, 1]
  settings: [overlay=tiny, total_steps=600, warmup_steps=200, reset.interval=200, eval.every=200, eval.episodes=1]
